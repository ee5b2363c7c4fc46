#!/usr/bin/env bash
# How OpenMP's wait policy and thread binding hold up on an idle and on a shared machine: times one
# command (default: 300 steps of the 24x24 tumbler on 2 threads, no output) under each setting,
# alone and beside a competing busy process (one core's worth of `yes`), and prints the median of
# GRANFLOW_WAIT_REPS (3) runs per cell as a table. A benchmark, not a test: run it on an otherwise
# idle machine, after a build (build/granflow).
#   bash scripts/omp_wait_study.sh                         # the tumbler
#   bash scripts/omp_wait_study.sh -- ctest -R Flow...     # any command, run in build/
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
reps="${GRANFLOW_WAIT_REPS:-3}"
unset OMP_WAIT_POLICY GOMP_SPINCOUNT OMP_PLACES
if [ "${1:-}" = "--" ]; then
  shift
  cmd=("$@")
else
  cmd=("$here/build/granflow" run "$here/cases/tumbler.toml" --set output.enabled=false --set time.max_steps=300
       --set flow.pressure=explicit --set grid.nx=24 --set grid.ny=24)
fi
# name | environment
settings=(
  "default (spin, then sleep)|"
  "OMP_WAIT_POLICY=passive|OMP_WAIT_POLICY=passive"
  "GOMP_SPINCOUNT=10000|GOMP_SPINCOUNT=10000"
  "OMP_WAIT_POLICY=active|OMP_WAIT_POLICY=active"
  "OMP_PROC_BIND=close (bound)|OMP_PROC_BIND=close OMP_PLACES=cores"
  "bound and passive|OMP_PROC_BIND=close OMP_PLACES=cores OMP_WAIT_POLICY=passive"
)
# GRANFLOW_WAIT_SETTINGS="0 4" picks rows of the list above (default: all).
if [ -n "${GRANFLOW_WAIT_SETTINGS:-}" ]; then
  picked=()
  for n in $GRANFLOW_WAIT_SETTINGS; do picked+=("${settings[$n]}"); done
  settings=("${picked[@]}")
fi
run_once() {  # env words, then prints wall seconds
  local t0 t1
  t0=$(date +%s.%N)
  (cd "$here/build" && env OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND=false $1 "${cmd[@]}" >/dev/null 2>&1)
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
echo "command: ${cmd[*]}"
echo "threads: ${OMP_NUM_THREADS:-2}, repetitions: $reps (median), $(nproc) cores, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| setting | idle [s] | beside a busy process [s] | slow-down |"
echo "| --- | --- | --- | --- |"
for s in "${settings[@]}"; do
  name="${s%%|*}"
  envs="${s#*|}"
  idle=()
  for _ in $(seq "$reps"); do idle+=("$(run_once "$envs")"); done
  yes >/dev/null &
  hog=$!
  busy=()
  for _ in $(seq "$reps"); do busy+=("$(run_once "$envs")"); done
  kill "$hog"
  wait "$hog" 2>/dev/null || true
  mi=$(median "${idle[@]}")
  mb=$(median "${busy[@]}")
  printf '| %s | %.2f | %.2f | %.1fx |\n' "$name" "$mi" "$mb" "$(echo "$mb / $mi" | bc -l)"
done
