#!/usr/bin/env bash
# The main job: sets everything up, builds, and runs the main case (default cases/tumbler.toml, the
# paper's rotating drum;
# pass another case file and granflow options after it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# One thread by default: the 24x24 and 32x32 tumbler step faster on 1 than on 2 (4.4 vs 5.8 ms at
# 24x24, perf/README.md); OMP_NUM_THREADS=2 pays from about 48x48 on.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
bash "$here/scripts/build.sh"
case_file="${1:-$here/cases/tumbler.toml}"
shift || true
cd "$here"
exec "$here/build/granflow" run "$case_file" "$@"
