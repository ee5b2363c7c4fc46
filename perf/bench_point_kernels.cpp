// The point-physics kernels of a flow time step, each on its own, over a synthetic dense-flow state
// (perf/flow_state.hpp). The flow scene does not exist yet, so these loops are perf-only stand-ins
// that call exactly the kernels/ functions the scene will call; the loops themselves use par_for
// like src/. Faces count as the work items ("cells") of the face kernels.
#include "kernels/hydrostatic.hpp"
#include "kernels/segregation.hpp"
#include "kernels/temperature_relaxation.hpp"
#include "perf/bench_common.hpp"
#include "perf/flow_state.hpp"

namespace {

using gf::Real;
using namespace gf::bench;

// Closures / EOS per cell from (Phi, T, c): Phimax, G, p_y, p, eta, eps, lambda, c_s.
// Traffic: read Phi, T, c (24), write p, eta, eps, lambda, c_s (40) = 64 B/cell.
void closures_eos(benchmark::State& state) {
  const gf::Grid g = square_grid(int(state.range(0)));
  const gf::Material mat = tumbler_material();
  const gf::Regularisation reg{1e-8};
  const gf::Array4 W = make_flow_prims(g, mat);
  gf::Array4 out("closure_out", 5, g.nk(), g.nj(), g.ni());
  for (auto _ : state) {
    gf::par_for("bench_closures_eos", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real Phi = W(kPhi, k, j, i), T = W(kT, k, j, i), c = W(kC, k, j, i);
      const Real G = gf::compress_G(Phi, gf::phimax(c, mat.packing));
      const Real p_y = gf::p_yield(Phi, G, mat);
      out(0, k, j, i) = gf::pressure(Phi, T, G, mat);
      out(1, k, j, i) = gf::viscosity(Phi, T, G, p_y, mat, reg);
      out(2, k, j, i) = gf::dissipation(Phi, T, G, p_y, mat, reg);
      out(3, k, j, i) = gf::conductivity(Phi, T, G, p_y, mat, reg);
      out(4, k, j, i) = gf::safe_sqrt(gf::sound_speed2(Phi, T, c, mat));
    });
    Kokkos::fence();
  }
  set_rates(state, double(g.cells()), 64.0);
}
BENCHMARK(closures_eos)->Apply(grid_sizes)->UseRealTime();

KOKKOS_INLINE_FUNCTION gf::CellPrim cell_prim(const gf::Array4& W, int k, int j, int i) {
  return {W(kPhi, k, j, i), W(kUn, k, j, i), W(kUt, k, j, i), W(kT, k, j, i), W(kC, k, j, i), W(kP, k, j, i)};
}

// Well-balanced MUSCL reconstruction of both sides + HLLC at every x face i-1/2 of the interior.
// Traffic: read the 6 primitives (48, each cell once), write 5 flux components and the 2 side
// corrections (56) = 104 B/face.
void reconstruct_riemann(benchmark::State& state) {
  const int n = int(state.range(0));
  const gf::Grid g = square_grid(n);
  const gf::Material mat = tumbler_material();
  const gf::Array4 W = make_flow_prims(g, mat);
  gf::Array4 F("face_flux", 7, g.nk(), g.nj(), g.ni());
  const gf::Box in = g.interior();
  const Real h = g.dx, g_d = -9.81, Phi_vacuum = 1e-6;  // gravity along the swept direction
  const gf::Limiter lim = gf::Limiter::MC;
  for (auto _ : state) {
    gf::par_for("bench_reconstruct_riemann", gf::Box{in.kl, in.ku, in.jl, in.ju, in.il, in.iu + 1},
                KOKKOS_LAMBDA(const int k, const int j, const int i) {
                  const gf::CellPrim a = cell_prim(W, k, j, i - 2), b = cell_prim(W, k, j, i - 1);
                  const gf::CellPrim c = cell_prim(W, k, j, i), d = cell_prim(W, k, j, i + 1);
                  const gf::SideRecon L = gf::reconstruct_side(a, b, c, Real(1), g_d, h, lim, mat);
                  const gf::SideRecon R = gf::reconstruct_side(b, c, d, Real(-1), g_d, h, lim, mat);
                  const gf::FlowFlux f = gf::hllc_flux(L.face, R.face, Phi_vacuum);
                  F(0, k, j, i) = f.mass;
                  F(1, k, j, i) = f.mom_n;
                  F(2, k, j, i) = f.mom_t;
                  F(3, k, j, i) = f.heat;
                  F(4, k, j, i) = f.small;
                  F(5, k, j, i) = L.correction;
                  F(6, k, j, i) = R.correction;
                });
    Kokkos::fence();
  }
  set_rates(state, double(n) * (n + 1), 104.0);
}
BENCHMARK(reconstruct_riemann)->Apply(grid_sizes)->UseRealTime();

// Segregation flux through every y face j-1/2 (g along -y): mass flux, face shares c, Phi_f and
// T_f from the two cells. Traffic: read F_mass, c, Phi, T (32), write the phi flux (8) = 40 B/face.
void segregation_flux(benchmark::State& state) {
  const int n = int(state.range(0));
  const gf::Grid g = square_grid(n);
  const gf::Material mat = tumbler_material();
  const gf::Array4 W = make_flow_prims(g, mat);
  gf::Array3 mass("mass_flux", g.nk(), g.nj(), g.ni()), out("phi_flux", g.nk(), g.nj(), g.ni());
  gf::par_for("bench_mass_flux", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    mass(k, j, i) = W(kPhi, k, j, i) * W(kUn, k, j, i);
  });
  const gf::Box in = g.interior();
  const Real S0 = 1.5, g_dot_n = -9.81;
  for (auto _ : state) {
    gf::par_for("bench_segregation_flux", gf::Box{in.kl, in.ku, in.jl, in.ju + 1, in.il, in.iu},
                KOKKOS_LAMBDA(const int k, const int j, const int i) {
                  const Real Phi_f = Real(0.5) * (W(kPhi, k, j - 1, i) + W(kPhi, k, j, i));
                  const Real T_f = Real(0.5) * (W(kT, k, j - 1, i) + W(kT, k, j, i));
                  const Real q_n = gf::segregation_q_n(S0, T_f, g_dot_n);
                  out(k, j, i) = gf::segregation_face_flux(mass(k, j, i), W(kC, k, j - 1, i), W(kC, k, j, i), Phi_f, q_n);
                });
    Kokkos::fence();
  }
  set_rates(state, double(n) * (n + 1), 40.0);
}
BENCHMARK(segregation_flux)->Apply(grid_sizes)->UseRealTime();

// Exact frozen-coefficient T relaxation per cell (the stiff local source), written out of place so
// every repetition does the same work. Traffic: read T, Phi, c, S2 (32), write T (8) = 40 B/cell.
void local_sources(benchmark::State& state) {
  const gf::Grid g = square_grid(int(state.range(0)));
  const gf::Material mat = tumbler_material();
  const gf::Array4 W = make_flow_prims(g, mat);
  const gf::Array3 S2 = make_shear_field(g);
  gf::Array3 T_new("T_new", g.nk(), g.nj(), g.ni());
  const Real dt = 4e-5;  // the explicit acoustic step of MODEL.md section 3 at 128 cells
  for (auto _ : state) {
    gf::par_for("bench_local_sources", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real Phi = W(kPhi, k, j, i);
      const Real G = gf::compress_G(Phi, gf::phimax(W(kC, k, j, i), mat.packing));
      const Real p_y = gf::p_yield(Phi, G, mat);
      T_new(k, j, i) = gf::relax_temperature(W(kT, k, j, i), dt, S2(k, j, i), G, p_y, Phi, mat);
    });
    Kokkos::fence();
  }
  set_rates(state, double(g.cells()), 40.0);
}
BENCHMARK(local_sources)->Apply(grid_sizes)->UseRealTime();

}  // namespace
