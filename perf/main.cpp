// Benchmark entry point: Kokkos lives around the whole run; the equality checks of the loop-pattern
// study and the scene cross-check run once, untimed, before any benchmark.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>

#include <cstdio>
#include <string>

#include "kernels/types.hpp"
#include "perf/checks.hpp"

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("kokkos_execution_space", gf::ExecSpace::name());
  benchmark::AddCustomContext("kokkos_concurrency", std::to_string(gf::ExecSpace().concurrency()));
  const std::string failure = gf::bench::check_patterns_agree();
  if (!failure.empty()) {
    std::fprintf(stderr, "granflow_bench: %s\n", failure.c_str());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
