#!/usr/bin/env bash
# The main job: sets everything up, builds, and runs the main case (default cases/tumbler.toml, the
# paper's rotating drum;
# pass another case file and granflow options after it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Two threads by default: from 48x48 on the drum steps faster on 2 threads than on 1; grids up to
# 32x32 step faster on 1 (their many small kernels pay more in barriers than a core gives).
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
bash "$here/scripts/build.sh"
case_file="${1:-$here/cases/tumbler.toml}"
shift || true
cd "$here"
exec "$here/build/granflow" run "$case_file" "$@"
