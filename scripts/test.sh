#!/usr/bin/env bash
# The test command: sets everything up on a fresh Debian bookworm machine, builds with warnings as
# errors, runs the GoogleTest suite through CTest on 2 OpenMP threads, then smoke-runs the benchmarks.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-false}"
GRANFLOW_BUILD_DIR="$here/build" bash "$here/scripts/build.sh" -DGRANFLOW_WERROR=ON
cd "$here/build"
ctest --output-on-failure --timeout 900
if [ -x perf/granflow_bench ]; then
  echo "[test] benchmark smoke run (tiny sizes, not a timing)"
  GRANFLOW_BENCH_SMOKE=1 ./perf/granflow_bench --benchmark_min_time=0.001 >/dev/null
  echo "[test] benchmark smoke run passed"
fi
