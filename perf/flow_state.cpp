#include "perf/flow_state.hpp"

namespace gf::bench {

Array4 make_flow_prims(const Grid& grid, const Material& mat) {
  Array4 W("flow_prims", kFlowPrims, grid.nk(), grid.nj(), grid.ni());
  const Grid g = grid;
  const Real k = 2 * 3.14159265358979323846;
  par_for("bench_flow_prims", grid.all(), KOKKOS_LAMBDA(const int kk, const int j, const int i) {
    const Real x = g.xc(i), y = g.yc(j);
    const Real Phi = Real(0.51) + Real(0.1) * kmath::sin(k * x) * kmath::cos(k * y);  // 0.41 .. 0.61
    const Real T = Real(1e-3) * (Real(1.01) + kmath::sin(3 * k * x + k * y));           // 1e-5 .. 2e-3
    const Real c = Real(0.5) + Real(0.4) * kmath::cos(2 * k * y);
    const Real G = compress_G(Phi, phimax(c, mat.packing));
    W(kPhi, kk, j, i) = Phi;
    W(kUn, kk, j, i) = Real(0.05) * kmath::sin(k * y);
    W(kUt, kk, j, i) = Real(0.05) * kmath::cos(k * x);
    W(kT, kk, j, i) = T;
    W(kC, kk, j, i) = c;
    W(kP, kk, j, i) = pressure(Phi, T, G, mat);
  });
  Kokkos::fence();
  return W;
}

Array3 make_shear_field(const Grid& grid) {
  Array3 S2("shear_S2", grid.nk(), grid.nj(), grid.ni());
  const Grid g = grid;
  const Real k = 2 * 3.14159265358979323846;
  // T_eq = 1.5 eta0 S2 / eps0 = 3.2e-6 S2 with the tumbler defaults: 0 .. 2e-3 for S2 in 0 .. 620.
  par_for("bench_shear_field", grid.all(), KOKKOS_LAMBDA(const int kk, const int j, const int i) {
    S2(kk, j, i) = Real(310) * (1 + kmath::sin(k * g.xc(i) + 2 * k * g.yc(j)));
  });
  Kokkos::fence();
  return S2;
}

}  // namespace gf::bench
