#include "perf/checks.hpp"

#include <sstream>

#include "mesh/boundary.hpp"
#include "perf/advection_patterns.hpp"
#include "physics/advection_scene.hpp"
#include "physics/ssp_rk.hpp"

namespace gf::bench {

namespace {

// Number of entries (all components, ghosts included) where a and b differ in any bit.
long long count_differences(const Array4& a, const Array4& b) {
  auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
  auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  const size_t n = ha.size();
  long long diff = 0;
  for (size_t m = 0; m < n; ++m)
    if (!(ha.data()[m] == hb.data()[m])) ++diff;
  return diff;
}

// Not square and ny not a multiple of the strip height, so index mix-ups and ragged strips show.
Grid check_grid() {
  Grid g;
  g.nx = 40;
  g.ny = 24;
  g.dx = 1.0 / 40;
  g.dy = 1.0 / 24;
  return g;
}

}  // namespace

std::string check_patterns_agree() {
  std::ostringstream err;
  const Grid g = check_grid();
  const AdvectionSetup setup{};  // the scene's defaults: velocity, limiter, CFL
  const AdvectionDivergence div(g, setup.ux, setup.uy, setup.limiter);
  const Array4 U = make_advection_state(g);
  Array4 ref("check_ref", 2, g.nk(), g.nj(), g.ni()), out("check_out", 2, g.nk(), g.nj(), g.ni());
  div.run(LoopPattern::FusedMDRange, U, ref);
  for (int p = 1; p < kLoopPatterns; ++p) {
    Kokkos::deep_copy(out, 0.0);
    div.run(LoopPattern(p), U, out);
    Kokkos::fence();
    if (const long long d = count_differences(ref, out))
      err << "pattern " << pattern_name(LoopPattern(p)) << " differs from fused_mdrange in " << d << " values; ";
  }

  // Fused stage vs the two kernels of src/ (a = 0.5, b = 0.5: the second SSP-RK2 stage).
  const Real dt = 0.3 * g.dx;
  Array4 U0("check_U0", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(U0, U);
  Array4 U_two = Array4("check_two", 2, g.nk(), g.nj(), g.ni()), U_one("check_one", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(U_two, U);
  Kokkos::deep_copy(U_one, U);
  div.run(LoopPattern::Split, U_two, ref);
  rk_combine(g, 2, 0.5, 0.5, dt, U_two, U0, ref);
  div.fused_stage(U, U0, 0.5, 0.5, dt, U_one);
  Kokkos::fence();
  if (const long long d = count_differences(U_two, U_one))
    err << "fused stage differs from flux_divergence + rk_combine in " << d << " values; ";

  // The perf functor is the scene's physics: one SSP-RK2 step each way from the scene's own state.
  AdvectionSetup s = setup;
  s.grid = g;
  AdvectionScene scene(s);
  const Array4 V = scene.state().U;
  Array4 W("check_W", 2, g.nk(), g.nj(), g.ni()), W0("check_W0", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(W, V);
  const Real step = scene.stable_dt();
  scene.advance(step);
  StateLayout layout;
  layout.add_scalar("Phi");
  layout.add_scalar("phi");
  const MirrorParity parity = mirror_parity(layout);
  auto L = [&](const Array4& X, const Array4& dXdt) { div.run(LoopPattern::Split, X, dXdt); };
  auto fill = [&](const Array4& X) { fill_ghosts(g, Boundaries{}, parity, X); };
  ssp_rk2(g, 2, step, W, W0, out, L, fill);
  Kokkos::fence();
  if (const long long d = count_differences(scene.state().U, W))
    err << "perf face flux differs from AdvectionScene::advance in " << d << " values; ";
  return err.str();
}

}  // namespace gf::bench
