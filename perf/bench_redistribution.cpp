// Cut-cell state redistribution (src/mesh/state_redistribution) on the drum: a circle of radius
// 0.45 in the unit square, 5 conserved components (the flow state in 2D).
#include "mesh/state_redistribution.hpp"
#include "perf/bench_common.hpp"

namespace {

using gf::Real;

void state_redistribution(benchmark::State& state) {
  const int n = int(state.range(0));
  const gf::Grid g = gf::bench::square_grid(n);
  const gf::EBGeometry eb = gf::build_circle_geometry(g, gf::CircleWall{0.5, 0.5, 0.45});
  const gf::StateRedistribution srd(g, eb);
  const int nvar = 5;
  gf::Array4 U("srd_state", nvar, g.nk(), g.nj(), g.ni());
  const gf::Grid gg = g;
  gf::par_for("bench_srd_init", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    for (int v = 0; v < nvar; ++v) U(v, k, j, i) = Real(1 + v) + kmath::sin(Real(7) * gg.xc(i) + Real(3 + v) * gg.yc(j));
  });
  // Cells that merge or are merged with do the averaging work; all others only read their mask
  // and count.
  const gf::Array3 nrs = srd.overlap_counts();
  const gf::IArray3 nbhd = srd.neighbourhood_masks();
  int active = 0;
  gf::par_reduce("bench_srd_active", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, int& a) {
    const int m = nbhd(k, j, i);
    a += (m != 0 && (m != gf::srd_bit(0, 0) || nrs(k, j, i) > 1)) ? 1 : 0;
  }, Kokkos::Sum<int>(active));
  srd.apply(U, nvar);  // untimed: the first call allocates its scratch
  Kokkos::fence();
  for (auto _ : state) {
    srd.apply(U, nvar);
    Kokkos::fence();
  }
  // Traffic: both kernels read mask (4) and N_j (8) of every interior cell = 24 B/cell; an active
  // cell also reads kappa and Vhat (16), reads U and writes qhat (2 nvar 8), reads qhat and writes
  // U (2 nvar 8): 16 + 32 nvar B (neighbours' values come from cache).
  const double cells = double(g.cells()), frac = active / cells;
  gf::bench::set_rates(state, cells, 24.0 + frac * (16.0 + 32.0 * nvar));
  state.counters["active_fraction"] = frac;
}
BENCHMARK(state_redistribution)->Apply(gf::bench::grid_sizes)->UseRealTime();

}  // namespace
