// The implicit-diffusion solvers of src/solvers on the problems of perf/diffusion_problem.hpp
// (the case: the 1e8-contrast drum): operator apply, one V-cycle, and the convergence numbers that say
// whether multigrid stays grid-independent (counters, measured untimed before the timed loop).
#include <cmath>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "perf/bench_common.hpp"
#include "perf/diffusion_problem.hpp"
#include "solvers/multigrid.hpp"
#include "solvers/vector_ops.hpp"

namespace {

using gf::Array3;
using gf::Real;

Array3 field_like(const gf::Grid& g, const char* name) { return Array3(std::string(name), g.nk(), g.nj(), g.ni()); }

// Grid sizes x the three problems of perf/diffusion_problem.hpp.
template <int kMaxN>
void sizes_and_cases(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "case"});
  const bool smoke = gf::bench::smoke_mode();
  for (int c = 0; c < 3; ++c) {
    if (smoke) {
      b->Args({16, c})->Args({32, c});
    } else {
      for (int n = 128; n <= kMaxN; n *= 2) b->Args({n, c});
    }
  }
}

Real norm(const gf::Grid& g, const Array3& v) {
  const gf::Array4 v4 = gf::as_components(v);
  return std::sqrt(gf::dot(g.interior(), v4, v4));
}

// y = A x. Traffic: read a, wx, wy, x, write y = 40 B/cell.
void operator_apply(benchmark::State& state) {
  const gf::bench::DiffusionProblem p = gf::bench::make_diffusion_problem(int(state.range(0)), gf::bench::DiffusionCase::DrumContrast);
  const gf::Grid& g = p.op.grid;
  Array3 y = field_like(g, "apply_y");
  for (auto _ : state) {
    p.op.apply(p.b, y);
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(g.cells()), 40.0);
}
BENCHMARK(operator_apply)->Apply(gf::bench::grid_sizes)->UseRealTime();

// Residual reduction of the stationary iteration x += V(b - A x) from x = 0: worst ratio over
// cycles 2..kCycles (the first can beat the asymptotic rate) and the geometric mean over all.
constexpr int kCycles = 6;
// Computed once per problem (not per repetition: it is deterministic and costs 6 V-cycles).
void cycle_factors(const gf::bench::DiffusionProblem& p, const gf::Multigrid& mg, int kind, Real& worst, Real& mean) {
  static std::map<std::pair<int, int>, std::pair<Real, Real>> cache;
  const gf::Grid& g = p.op.grid;
  const auto key = std::make_pair(g.nx, kind);
  if (const auto hit = cache.find(key); hit != cache.end()) {
    worst = hit->second.first;
    mean = hit->second.second;
    return;
  }
  Array3 x = field_like(g, "mg_x"), r = field_like(g, "mg_r"), z = field_like(g, "mg_z");
  std::vector<Real> hist;
  p.op.residual(p.b, x, r);
  hist.push_back(norm(g, r));
  for (int c = 0; c < kCycles; ++c) {
    mg.vcycle(r, z);
    gf::par_for("bench_mg_correct", g.interior(),
                KOKKOS_LAMBDA(const int k, const int j, const int i) { x(k, j, i) += z(k, j, i); });
    p.op.residual(p.b, x, r);
    hist.push_back(norm(g, r));
  }
  worst = 0;
  for (int c = 2; c <= kCycles; ++c) worst = std::fmax(worst, hist[c] / hist[c - 1]);
  mean = std::pow(hist[kCycles] / hist[0], 1.0 / kCycles);
  cache[key] = {worst, mean};
}

// One V(2,2)-cycle z = B r. Traffic model (the cycle is many small kernels): on the fine level 8
// red-black colour passes each streaming wx, wy, 1/diag, b, x and writing x (48 B), the residual
// (48), zeroing x (8), restriction (8) and operator-dependent prolongation (read wx, wy, x, write
// x: 32) = 480 B/cell, times 4/3 for the coarser levels = 640 B per fine cell.
void mg_vcycle(benchmark::State& state) {
  const gf::bench::DiffusionProblem p = gf::bench::make_diffusion_problem(int(state.range(0)), gf::bench::DiffusionCase(state.range(1)));
  state.SetLabel(gf::bench::case_name(gf::bench::DiffusionCase(state.range(1))));
  const gf::Grid& g = p.op.grid;
  gf::Multigrid mg;
  mg.setup(p.op);
  Real worst = 0, mean = 0;
  cycle_factors(p, mg, int(state.range(1)), worst, mean);
  Array3 z = field_like(g, "vcycle_z");
  for (auto _ : state) {
    mg.vcycle(p.b, z);
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(g.cells()), 640.0);
  state.counters["levels"] = mg.num_levels();
  state.counters["factor_worst"] = worst;
  state.counters["factor_mean"] = mean;
}
BENCHMARK(mg_vcycle)->Apply(sizes_and_cases<2048>)->UseRealTime();

// PCG with one V-cycle as preconditioner, from x = 0 to ||r|| <= 1e-10 ||b||: time per solve and
// the iteration count; one solve per repetition, up to 1024^2 (a 2048^2 solve would take ~20 s). No traffic model (iterations vary): bytes_per_cell is left at 0.
void mg_pcg_solve(benchmark::State& state) {
  const gf::bench::DiffusionProblem p = gf::bench::make_diffusion_problem(int(state.range(0)), gf::bench::DiffusionCase(state.range(1)));
  state.SetLabel(gf::bench::case_name(gf::bench::DiffusionCase(state.range(1))));
  const gf::Grid& g = p.op.grid;
  gf::Multigrid mg;
  mg.setup(p.op);
  Array3 x = field_like(g, "pcg_x");
  gf::PcgWorkspace ws;
  gf::SolveControls controls;
  controls.rtol = 1e-10;
  controls.max_iterations = 200;
  gf::SolveStats st;
  for (auto _ : state) {
    gf::set_zero(g.interior(), x);
    st = gf::solve_mg_pcg(p.op, mg, p.b, x, ws, controls);
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(g.cells()), 0.0);
  state.counters["pcg_iterations"] = st.iterations;
  state.counters["converged"] = st.converged ? 1 : 0;
  state.counters["rel_residual"] = st.rel_residual;
}
BENCHMARK(mg_pcg_solve)->Apply(sizes_and_cases<1024>)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
