#!/usr/bin/env bash
# The test command: sets everything up on a fresh Debian bookworm machine, then
#   1. main    builds with warnings as errors, runs the GoogleTest suite through CTest, one test per
#              core at a time (ctest -j, one OpenMP thread each, the long tests first), smoke-runs the
#              benchmarks;
#   2. asan    builds the tests again with AddressSanitizer + UndefinedBehaviorSanitizer
#              (build-asan/, RelWithDebInfo) and runs them; any report fails the run;
#   3. fuzz    builds the libFuzzer target of the case-file layer with clang (build-fuzz/) and fuzzes
#              it for GRANFLOW_FUZZ_SECONDS (default 60) through CTest; any finding fails the run.
# GRANFLOW_TEST_SECTIONS="main asan fuzz" (the default) picks sections; asan and fuzz expect the
# setup that main does (scripts/setup.sh) to have been done.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# The benchmark smoke run's threads, bound to cores unless the caller sets its own; each test sets
# its own one thread (tests/CMakeLists.txt).
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_PROC_BIND="${OMP_PROC_BIND:-close}" OMP_PLACES="${OMP_PLACES:-cores}"
sections="${GRANFLOW_TEST_SECTIONS:-main asan fuzz}"
jobs=$(nproc)
section() { echo; echo "==== [test] $* ===="; }
wants() { case " $sections " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }

if wants main; then
  section "1/3 build (warnings as errors) and unit, verification and robustness tests"
  GRANFLOW_BUILD_DIR="$here/build" bash "$here/scripts/build.sh" -DGRANFLOW_WERROR=ON
  (cd "$here/build" && ctest -j"$jobs" --output-on-failure --timeout 900)
  if [ -x "$here/build/perf/granflow_bench" ]; then
    echo "[test] benchmark smoke run (tiny sizes, not a timing)"
    (cd "$here/build" && GRANFLOW_BENCH_SMOKE=1 ./perf/granflow_bench --benchmark_min_time=0.001 >/dev/null)
    echo "[test] benchmark smoke run passed"
  fi
fi

if wants asan; then
  section "2/3 tests under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)"
  # Kokkos and HDF5 are not instrumented; that is fine for finding our own bugs. LeakSanitizer stays
  # on (the suite is leak-free); UBSan does not recover (-fno-sanitize-recover), so a report fails.
  mkdir -p "$here/build-asan"
  cmake -S "$here" -B "$here/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANFLOW_SANITIZE=ON \
    -DGRANFLOW_WERROR=ON -DGRANFLOW_BUILD_PERF=OFF >"$here/build-asan/configure.log" 2>&1 ||
    { cat "$here/build-asan/configure.log"; exit 1; }
  cmake --build "$here/build-asan" -j"$jobs"
  # The long physics runs (thousands of steps of the flow solver) are left to the main section: under
  # the sanitizers they would take most of CI's time and exercise no code the short tests do not.
  (cd "$here/build-asan" &&
    UBSAN_OPTIONS="print_stacktrace=1" ctest -j"$jobs" --output-on-failure --timeout 900 \
      -E '^(Tumbler|FlowLithostatic|FlowSettledBed|FlowFloors|FlowSegregation|FlowDamBreak|FlowShear.Starting|Advection.SecondOrder|DrumFlow.DefaultDrum|ShearRateLaw.Steady)')
fi

if wants fuzz; then
  section "3/3 libFuzzer on the case-file parser and --set (clang, build-fuzz/, ${GRANFLOW_FUZZ_SECONDS:-60} s)"
  mkdir -p "$here/build-fuzz"
  CC=clang CXX=clang++ cmake -S "$here" -B "$here/build-fuzz" -DGRANFLOW_FUZZ=ON -DGRANFLOW_BUILD_TESTS=OFF \
    -DGRANFLOW_BUILD_PERF=OFF -DGRANFLOW_WERROR=ON -DGRANFLOW_FUZZ_SECONDS="${GRANFLOW_FUZZ_SECONDS:-60}" \
    >"$here/build-fuzz/configure.log" 2>&1 || { cat "$here/build-fuzz/configure.log"; exit 1; }
  cmake --build "$here/build-fuzz" --target fuzz_config -j"$jobs"
  (cd "$here/build-fuzz" && ctest --output-on-failure)
fi
section "all requested sections passed: $sections"
