// Whole time steps of the flow and segregation scenes, built from their case files through the scene
// registry exactly as `granflow run` builds them (output off), after a spin-up so the implicit solves
// iterate as in a running case. Counters: cells/s (cell updates per second of wall time) and, for the
// flow scenes, the viscous CG iterations of the last timed step.
//   scene_step_tumbler/n/stress: the drum (segregation on, explicit pressure), symmetric (0, the default) or gradient
//     (1, the paper's literal form) viscous stress: the same preconditioner on both.
//   scene_step_dam_break/n/seg: the dam break on n x n/2 cells with segregation off (0) or on (1):
//     a scene pays for segregation only when it has it.
//   scene_step_segregation_frozen/n: frozen-flow segregation on n x n cells (no flow solve at all).
//   scene_run_lithostatic/ny/implicit, scene_run_dam_break/n/implicit: a run over a fixed simulated
//     time (the settling column from its uniform start on 4 x ny cells, the dam break on n x n/2),
//     explicit (0) or implicit (1) pressure: their steps differ in size and cost, so the counter that
//     matters is simulated seconds per wall second (sim_rate), with the steps taken.
//   scene_run_tumbler/n/implicit: the drum on n x n cells over its first 0.1 s (the wall sets the bed
//     turning), explicit (0) or implicit (1) pressure: steps, steps per second, sim_rate. The window
//     is not the developed flow (its implicit step is larger there than at 30 s): the full runs'
//     step counts and wall times are in docs/performance.md.
#include <algorithm>
#include <string>
#include <vector>

#include "perf/bench_common.hpp"
#include "physics/flow/flow_scene.hpp"
#include "scenes/registry.hpp"

namespace {

std::unique_ptr<gf::Scene> build_case(const std::string& file, std::vector<std::string> sets) {
  sets.push_back("output.enabled=false");
  const gf::LoadedCase lc = gf::load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + file, sets);
  return lc.scene->build(lc.params);
}

// Times scene steps of the stable size after `spin_up` untimed ones.
void time_steps(benchmark::State& state, gf::Scene& scene, int spin_up, double cells) {
  for (int s = 0; s < spin_up; ++s) scene.advance(scene.stable_dt());
  for (auto _ : state) {
    scene.advance(scene.stable_dt());
    Kokkos::fence();
  }
  state.counters["cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  const auto names = scene.extra_columns();
  const auto values = scene.extra_values();
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == "viscous_iterations") state.counters["viscous_iterations"] = values[c];
}

// Registers (n, variant) for variant 0 and 1 over the sizes (smoke mode: smoke_n only).
void sizes_and_two_variants(benchmark::internal::Benchmark* b, int smoke_n, std::vector<int> sizes) {
  if (gf::bench::smoke_mode()) sizes = {smoke_n};
  for (int v = 0; v < 2; ++v)
    for (int n : sizes) b->Args({n, v});
}

void scene_step_tumbler(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::string stress = state.range(1) == 0 ? "symmetric" : "gradient";
  auto s = build_case("tumbler.toml", {"grid.nx=" + std::to_string(n), "grid.ny=" + std::to_string(n),
                                        "flow.pressure=explicit", "flow.viscous_stress=" + stress});
  // 0.02 s of drum rotation: the wall has set the bed moving.
  time_steps(state, *s, gf::bench::smoke_mode() ? 2 : 100, double(n) * n);
}
BENCHMARK(scene_step_tumbler)
    ->ArgNames({"n", "stress"})
    ->Apply([](benchmark::internal::Benchmark* b) { sizes_and_two_variants(b, 16, {24, 32, 48}); })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void scene_step_dam_break(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::string seg = state.range(1) ? "true" : "false";
  auto s = build_case("dam-break.toml", {"grid.nx=" + std::to_string(n), "grid.ny=" + std::to_string(n / 2),
                                          "segregation.enabled=" + seg});
  time_steps(state, *s, gf::bench::smoke_mode() ? 2 : 10, double(n) * (n / 2));
}
BENCHMARK(scene_step_dam_break)
    ->ArgNames({"n", "seg"})
    ->Apply([](benchmark::internal::Benchmark* b) { sizes_and_two_variants(b, 32, {64, 128, 256}); })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void scene_step_segregation_frozen(benchmark::State& state) {
  const int n = int(state.range(0));
  auto s = build_case("segregation-column.toml", {"grid.nx=" + std::to_string(n), "grid.ny=" + std::to_string(n)});
  time_steps(state, *s, 0, double(n) * n);
}
BENCHMARK(scene_step_segregation_frozen)
    ->ArgName("n")
    ->Apply([](benchmark::internal::Benchmark* b) {
      if (gf::bench::smoke_mode()) {
        b->Arg(32);
      } else {
        for (int n : {64, 128, 256}) b->Arg(n);
      }
    })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Runs a freshly built scene (construction untimed) to t_sim at its stable step.
void time_run(benchmark::State& state, const std::string& file, std::vector<std::string> sets, double t_sim,
              double cells) {
  long long steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto s = build_case(file, sets);
    state.ResumeTiming();
    steps = 0;
    while (s->state().time < t_sim * (1 - 1e-12)) {
      s->advance(std::min(s->stable_dt(), t_sim - s->state().time));
      ++steps;
    }
    Kokkos::fence();
  }
  state.counters["steps"] = double(steps);
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["sim_rate"] = benchmark::Counter(t_sim, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cells_per_s"] = benchmark::Counter(cells * double(steps), benchmark::Counter::kIsIterationInvariantRate);
}

const char* pressure_key(int64_t implicit) { return implicit ? "flow.pressure=implicit" : "flow.pressure=explicit"; }

void scene_run_lithostatic(benchmark::State& state) {
  const int ny = int(state.range(0));
  time_run(state, "lithostatic.toml", {"grid.ny=" + std::to_string(ny), "initial.state=uniform", pressure_key(state.range(1))},
           gf::bench::smoke_mode() ? 0.005 : 0.5, 4.0 * ny);
}
BENCHMARK(scene_run_lithostatic)
    ->ArgNames({"ny", "implicit"})
    ->Apply([](benchmark::internal::Benchmark* b) { sizes_and_two_variants(b, 16, {32, 64}); })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void scene_run_dam_break(benchmark::State& state) {
  const int n = int(state.range(0));
  time_run(state, "dam-break.toml",
           {"grid.nx=" + std::to_string(n), "grid.ny=" + std::to_string(n / 2), pressure_key(state.range(1))},
           gf::bench::smoke_mode() ? 0.002 : 0.05, double(n) * (n / 2));
}
BENCHMARK(scene_run_dam_break)
    ->ArgNames({"n", "implicit"})
    ->Apply([](benchmark::internal::Benchmark* b) { sizes_and_two_variants(b, 32, {64, 128}); })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void scene_run_tumbler(benchmark::State& state) {
  const int n = int(state.range(0));
  std::vector<std::string> sets = {"grid.nx=" + std::to_string(n), "grid.ny=" + std::to_string(n),
                                   pressure_key(state.range(1))};
  time_run(state, "tumbler.toml", sets, gf::bench::smoke_mode() ? 0.002 : 0.1, double(n) * n);
}
BENCHMARK(scene_run_tumbler)
    ->ArgNames({"n", "implicit"})
    ->Apply([](benchmark::internal::Benchmark* b) { sizes_and_two_variants(b, 16, {24, 32, 48, 64}); })
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
