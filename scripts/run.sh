#!/usr/bin/env bash
# The main job: sets everything up, builds, and runs the main case (default cases/tumbler.toml, the
# paper's rotating drum;
# pass another case file and granflow options after it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# One thread by default: the default 24x24 tumbler steps faster on 1 than on 2 (7.3 vs 10.0 ms,
# perf/README.md); OMP_NUM_THREADS=2 pays from 32x32 on.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" OMP_PROC_BIND="${OMP_PROC_BIND:-spread}" OMP_PLACES="${OMP_PLACES:-threads}"
bash "$here/scripts/build.sh"
case_file="${1:-$here/cases/tumbler.toml}"
shift || true
cd "$here"
exec "$here/build/granflow" run "$case_file" "$@"
