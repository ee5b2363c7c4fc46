// Whole time steps of the advection scene through its public interface, as the run loop drives it
// (the flow and segregation scenes: bench_flow_scenes.cpp).
#include "perf/bench_common.hpp"
#include "physics/advection_scene.hpp"

namespace {

// One SSP-RK2 step: copy U to U0 (read + write 16 each = 32), two stages of flux_divergence (96:
// read U, write and read back two face-flux arrays, write dUdt) + rk_combine (64), ghost fills
// (O(n), not counted) = 352 B/cell.
void scene_step_advection(benchmark::State& state) {
  gf::AdvectionSetup setup;
  setup.grid = gf::bench::square_grid(int(state.range(0)));
  gf::AdvectionScene scene(setup);
  const gf::Real dt = scene.stable_dt();
  for (auto _ : state) {
    scene.advance(dt);  // ends in a fence (ScopedPhase)
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(setup.grid.cells()), 352.0);
}
BENCHMARK(scene_step_advection)->Apply(gf::bench::grid_sizes)->UseRealTime();

}  // namespace
