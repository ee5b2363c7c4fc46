// The loop-pattern study of the advection flux divergence (see advection_patterns.hpp), and the
// flux + update step of one RK stage done the src/ way (two kernels) and fused (one kernel).
#include "perf/advection_patterns.hpp"
#include "perf/bench_common.hpp"
#include "physics/advection_scene.hpp"
#include "physics/ssp_rk.hpp"

namespace {

using gf::bench::LoopPattern;

void patterns(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "pattern"});
  const bool smoke = gf::bench::smoke_mode();
  for (int p = 0; p < gf::bench::kLoopPatterns; ++p) {
    if (smoke) {
      b->Args({16, p})->Args({32, p});
    } else {
      for (int n = 128; n <= 2048; n *= 2) b->Args({n, p});
    }
  }
}

void advection_flux_divergence(benchmark::State& state) {
  const int n = int(state.range(0));
  const LoopPattern pattern = LoopPattern(state.range(1));
  const gf::Grid g = gf::bench::square_grid(n);
  const gf::AdvectionSetup setup{};
  const gf::bench::AdvectionDivergence div(g, setup.ux, setup.uy, setup.limiter);
  const gf::Array4 U = gf::bench::make_advection_state(g);
  gf::Array4 dUdt("dUdt", 2, g.nk(), g.nj(), g.ni());
  for (auto _ : state) {
    div.run(pattern, U, dUdt);
    Kokkos::fence();
  }
  state.SetLabel(gf::bench::pattern_name(pattern));
  gf::bench::set_rates(state, double(g.cells()), gf::bench::pattern_bytes_per_cell(pattern));
}
BENCHMARK(advection_flux_divergence)->Apply(patterns)->UseRealTime();

// One RK stage as src/ does it: flux_divergence writes dUdt, rk_combine reads it back.
// Traffic: 96 (split flux: read U, write and read back the x and y face fluxes, write dUdt)
// + 64 (combine: read U0, U, dUdt, write U) = 160 B/cell.
void advection_flux_then_update(benchmark::State& state) {
  const int n = int(state.range(0));
  const gf::Grid g = gf::bench::square_grid(n);
  const gf::AdvectionSetup setup{};
  const gf::bench::AdvectionDivergence div(g, setup.ux, setup.uy, setup.limiter);
  const gf::Array4 U = gf::bench::make_advection_state(g);
  gf::Array4 U0("U0", 2, g.nk(), g.nj(), g.ni()), dUdt("dUdt", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(U0, U);
  const gf::Real dt = 1e-9;  // tiny: the state stays smooth over millions of repetitions
  for (auto _ : state) {
    div.run(LoopPattern::Split, U, dUdt);
    gf::rk_combine(g, 2, 0.5, 0.5, dt, U, U0, dUdt);
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(g.cells()), 160.0);
}
BENCHMARK(advection_flux_then_update)->Apply(gf::bench::grid_sizes)->UseRealTime();

// The same stage in one kernel (perf-only): read U and U0, write Unew = 48 B/cell.
void advection_fused_stage(benchmark::State& state) {
  const int n = int(state.range(0));
  const gf::Grid g = gf::bench::square_grid(n);
  const gf::AdvectionSetup setup{};
  const gf::bench::AdvectionDivergence div(g, setup.ux, setup.uy, setup.limiter);
  const gf::Array4 U = gf::bench::make_advection_state(g);
  gf::Array4 U0("U0", 2, g.nk(), g.nj(), g.ni()), Unew("Unew", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(U0, U);
  const gf::Real dt = 1e-9;
  for (auto _ : state) {
    div.fused_stage(U, U0, 0.5, 0.5, dt, Unew);
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(g.cells()), 48.0);
}
BENCHMARK(advection_fused_stage)->Apply(gf::bench::grid_sizes)->UseRealTime();

}  // namespace
