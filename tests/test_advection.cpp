// Foundation verification: smooth advection on a periodic grid converges at second order to the
// exact (shifted) cell averages, and the periodic update conserves mass to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "physics/advection_scene.hpp"

namespace {

gf::AdvectionSetup setup_for(int n) {
  gf::AdvectionSetup s;
  s.grid.nx = n;
  s.grid.ny = n;
  s.grid.dx = 1.0 / n;
  s.grid.dy = 1.0 / n;
  return s;
}

// Runs to t_end (one period in x: ux = 1 on a unit domain) and returns the L1 errors of Phi, phi.
std::pair<double, double> run(int n, double t_end) {
  gf::AdvectionScene scene(setup_for(n));
  while (scene.state().time < t_end - 1e-14) {
    const double dt = std::min(scene.stable_dt(), t_end - scene.state().time);
    scene.advance(dt);
  }
  return {scene.l1_error(0), scene.l1_error(1)};
}

}  // namespace

TEST(Advection, SecondOrderConvergence) {
  const int levels[3] = {64, 128, 256};
  double e[3][2];
  for (int l = 0; l < 3; ++l) {
    auto r = run(levels[l], 1.0);
    e[l][0] = r.first;
    e[l][1] = r.second;
  }
  for (int v = 0; v < 2; ++v) {
    for (int l = 1; l < 3; ++l) {
      const double order = std::log2(e[l - 1][v] / e[l][v]);
      std::printf("advection component %d: N=%d L1=%.3e order=%.3f\n", v, levels[l], e[l][v], order);
      EXPECT_GT(order, 1.8) << "component " << v << " between " << levels[l - 1] << " and " << levels[l];
    }
    EXPECT_LT(e[2][v], 1e-3) << "component " << v;
  }
}

TEST(Advection, PeriodicUpdateConservesMass) {
  gf::AdvectionScene scene(setup_for(48));
  const auto d0 = scene.diagnostics();
  for (int s = 0; s < 50; ++s) scene.advance(scene.stable_dt());
  const auto d1 = scene.diagnostics();
  EXPECT_NEAR(d1.total_mass, d0.total_mass, 1e-13 * d0.total_mass);
  EXPECT_NEAR(d1.total_small, d0.total_small, 1e-13 * d0.total_small);
}

TEST(Advection, LimiterKeepsBoundsOfInitialData) {
  // TVD: no new extrema beyond the initial range (with a small slack for the averaged initial data).
  gf::AdvectionScene scene(setup_for(40));
  for (int s = 0; s < 100; ++s) scene.advance(scene.stable_dt());
  const auto Phi = gf::interior_to_host(scene.state().grid, scene.state().U, 0);
  for (double v : Phi) {
    EXPECT_LE(v, 0.6 + 1e-12);
    EXPECT_GE(v, 0.4 - 1e-12);
  }
}
