#!/usr/bin/env bash
# The main job: sets everything up, builds, and runs the main case (default cases/tumbler.toml, the
# paper's rotating drum;
# pass another case file and granflow options after it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Two threads by default: the default tumbler (64x64, implicit pressure) runs its first 3 s in 38 s
# on 2 threads (2026-12-21, idle; 48x48's: 38 s on 2 against 46 s on 1); grids up to 32x32 step faster on 1
# (OMP_NUM_THREADS=1: 4.4 vs 5.8 ms per explicit step at 24x24, perf/README.md).
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
bash "$here/scripts/build.sh"
case_file="${1:-$here/cases/tumbler.toml}"
shift || true
cd "$here"
exec "$here/build/granflow" run "$case_file" "$@"
