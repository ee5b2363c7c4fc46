// The default drum's step in developed flow, per phase: the tumbler case (implicit pressure, MODEL.md's
// defaults) on n x n cells, run untimed to t = GRANFLOW_DRUM_SPINUP seconds (default 2: the bed has
// turned and the flowing layer formed), then timed step by step. Counters per step: wall ms, cell
// steps per second, the CG iterations of the viscous, conduction and pressure solves, the pressure
// Newton iterations, the segregation substeps, and the kernel launches (counted through Kokkos' tool
// hooks, also split by phase: launches_<phase>). Sizes 64 and 128 (GRANFLOW_DRUM_GRIDS, e.g.
// "64,128,256,512", sets others; smoke mode 16 to t = 0.01 s). 30 timed steps per run.
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "core/phase_timer.hpp"
#include "perf/bench_common.hpp"
#include "scenes/registry.hpp"

namespace {

double drum_spin_up() {
  if (gf::bench::smoke_mode()) return 0.01;
  const char* s = std::getenv("GRANFLOW_DRUM_SPINUP");
  return s ? std::atof(s) : 2.0;
}

std::vector<int> drum_grids() {
  if (gf::bench::smoke_mode()) return {16};
  const char* s = std::getenv("GRANFLOW_DRUM_GRIDS");
  std::vector<int> n;
  std::stringstream in(s ? s : "64,128");
  for (std::string item; std::getline(in, item, ',');) n.push_back(std::atoi(item.c_str()));
  return n;
}

void scene_step_drum_developed(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::string N = std::to_string(n);
  const gf::LoadedCase lc = gf::load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/tumbler.toml",
                                          {"grid.nx=" + N, "grid.ny=" + N, "output.enabled=false"});
  auto scene = lc.scene->build(lc.params);
  const double t_spin = drum_spin_up();
  while (scene->state().time < t_spin) scene->advance(scene->stable_dt());
  const auto names = scene->extra_columns();
  std::vector<double> sums(names.size(), 0.0);
  gf::PhaseTimers& timers = gf::PhaseTimers::global();
  const auto launches_before = timers.launches();
  long long steps = 0;
  gf::count_kernel_launches();
  for (auto _ : state) {
    scene->advance(scene->stable_dt());
    Kokkos::fence();
    const auto v = scene->extra_values();
    for (std::size_t c = 0; c < v.size(); ++c) sums[c] += v[c];
    ++steps;
  }
  gf::stop_counting_kernel_launches();
  state.counters["cells_per_s"] = benchmark::Counter(double(n) * n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["t_start"] = t_spin;
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c].find("iterations") != std::string::npos || names[c].find("substeps") != std::string::npos)
      state.counters[names[c]] = sums[c] / double(steps);
  double all = 0;
  for (const auto& [phase, count] : timers.launches()) {
    const auto it = launches_before.find(phase);
    const double per_step = double(count - (it == launches_before.end() ? 0 : it->second)) / double(steps);
    state.counters["launches_" + phase] = per_step;
    all += per_step;
  }
  state.counters["launches"] = all;
}
BENCHMARK(scene_step_drum_developed)
    ->ArgName("n")
    ->Apply([](benchmark::internal::Benchmark* b) {
      for (int n : drum_grids()) b->Arg(n);
    })
    ->Iterations(gf::bench::smoke_mode() ? 3 : 30)  // a fixed count: each run of the function spins up anew
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
