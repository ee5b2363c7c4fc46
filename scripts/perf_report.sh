#!/usr/bin/env bash
# Regenerates the measured tables of docs/performance.md in one command: builds (scripts/build.sh), runs
# the benchmark suite on 1 and then 2 OpenMP threads (medians of 5 repetitions), writes the JSON to
# out/perf/ and rewrites the generated part of docs/performance.md with perf/make_report.py.
# Environment: GRANFLOW_BENCH_MIN_TIME (seconds per repetition, default 0.1),
# GRANFLOW_BENCH_FILTER (a --benchmark_filter regex, default all). About 10 minutes on 2 idle
# cores, twice that when other jobs share them.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${GRANFLOW_BUILD_DIR:-$here/build}"
GRANFLOW_BUILD_DIR="$build" bash "$here/scripts/build.sh" -DGRANFLOW_BUILD_PERF=ON
bench="$build/perf/granflow_bench"
out="$here/out/perf"
mkdir -p "$out"
lscpu > "$out/lscpu.txt"
unset GRANFLOW_BENCH_SMOKE
min_time="${GRANFLOW_BENCH_MIN_TIME:-0.1}"
echo "min_time $min_time" > "$out/settings.txt"
for threads in 1 2; do
  echo "[perf] running on $threads thread(s)"
  OMP_NUM_THREADS=$threads OMP_PROC_BIND=spread OMP_PLACES=threads "$bench" \
    --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_min_time="$min_time" \
    --benchmark_filter="${GRANFLOW_BENCH_FILTER:-.}" \
    --benchmark_out="$out/threads_$threads.json" --benchmark_out_format=json > "$out/threads_$threads.log"
done
/usr/bin/python3 "$here/perf/make_report.py" "$out" "$here/docs/performance.md"
echo "[perf] wrote $here/docs/performance.md (raw results in $out)"
