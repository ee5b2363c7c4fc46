// Diffusive remixing on the flow solver: cases/remixing-column.toml, the segregating
// column of cases/segregation-packing.toml kept agitated at a fixed T, with segregation.remixing on
// and the packing independent of c. Its steady state balances segregation and remixing at every face,
// q Phi c (1 - c) = D Phi dc/dz (Gray & Chugunov 2006, MODEL.md 5.6), so ln(1/c - 1) is linear in
// height with slope q / D = S0 |g| / L_D exactly, whatever the column's Phi(z) and T (both q and D
// scale with sqrt(T), and Phi cancels). The fitted slope converges to it under refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "column_profile.hpp"
#include "flow_test_util.hpp"
#include "physics/state_check.hpp"

namespace {

using gf::test::build;
using gf::test::ColumnResult;
using gf::test::run_to;

// The case's 4 x ny column (lx = 0.04 m: the x remixing rate stays small, ly = 0.1 m, bed 75 %).
ColumnResult run_column(int ny, const std::string& pressure) {
  auto s = build("remixing-column", {"grid.ny=" + std::to_string(ny), "flow.pressure=" + pressure});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  const auto d0 = s->diagnostics();
  run_to(*s, 0.75);  // the case's t_end: 15 e-foldings of the slowest remixing mode (D (pi^2 + Pe^2 / 4) / H^2 = 20/s)
  const auto d1 = s->diagnostics();
  EXPECT_FALSE(f.check_state().has_value()) << *f.check_state();
  f.update_primitives();
  const gf::Grid g = f.state().grid;
  const std::vector<double> Phi = gf::interior_to_host(g, f.primitives(), gf::flow::wPhi);
  const std::vector<double> c = gf::interior_to_host(g, f.primitives(), gf::flow::wC);
  // Least-squares slope of ln(1/c - 1) against height over the bed rows (row means; the rows are
  // equal: the problem is uniform in x), leaving out the two rows below the dilute surface.
  int top = -1;
  for (int j = 0; j < g.ny; ++j)
    if (Phi[j * g.nx] > 0.5) top = j;
  ColumnResult r;
  const double slope = gf::test::fit_log_odds_slope(g, c, top - 2, r);
  // The exact slope from the case's parameters (cases/remixing-column.toml, MODEL.md's eta0, eps0).
  const double S0 = 1.5, gabs = 9.81, eta0 = 8e-4, eps0 = 371.0, CD = 0.042, dbar = 0.1;
  const double L_D = CD * dbar * dbar / std::sqrt(3 * eta0 / (2 * eps0));
  const double exact = S0 * gabs / L_D;
  r.slope_error = std::abs(slope / exact - 1);
  r.mass_drift = gf::test::relative_drift(d0.total_mass, d1.total_mass);
  r.small_drift = gf::test::relative_drift(d0.total_small, d1.total_small);
  std::printf("remixing column 4x%d (%s): slope of ln(1/c - 1) %.4f /m against q/D = %.4f /m (error %.3e, %d rows, "
              "c %.3f .. %.3f), mass drift %.1e, small mass drift %.1e\n",
              ny, pressure.c_str(), slope, exact, r.slope_error, r.cells_fitted, r.c_bottom, r.c_top, r.mass_drift,
              r.small_drift);
  return r;
}

template <int N>
void expect_converges(const std::string& pressure, const int (&ny)[N], double min_order) {
  const std::string label = "remixing column (" + pressure + ")";
  gf::test::expect_column_converges(label.c_str(), ny, min_order, 0.8, 0.3,
                                    [&](int n) { return run_column(n, pressure); });
}

TEST(FlowRemixing, SteadyColumnFollowsTheGrayChugunovProfileExplicitPressure) {
  expect_converges("explicit", {16, 32}, 1.8);  // second order (4x64 too: 2.18; its acoustic steps are slow)
}

TEST(FlowRemixing, SteadyColumnFollowsTheGrayChugunovProfileImplicitPressure) {
  expect_converges("implicit", {16, 32, 64}, 1.0);  // first order: the segregation substeps' splitting
}

// Remixing alone (S0 = 0) mixes a segregated column back to uniform c, conserving the small mass.
TEST(FlowRemixing, WithoutSegregationRemixingMixesTheColumnUniform) {
  auto s = build("remixing-column", {"grid.ny=16", "segregation.S0=0"});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  const gf::Grid g = f.state().grid;
  {  // small particles only in the lower half of the bed
    auto U = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), f.state().U);
    for (int j = g.ng; j < g.ng + g.ny; ++j)
      for (int i = g.ng; i < g.ng + g.nx; ++i)
        U(gf::flow::kSmall, 0, j, i) = j - g.ng < 6 ? U(gf::flow::kPhi, 0, j, i) : 0.0;
    Kokkos::deep_copy(f.state().U, U);
    f.refresh_ghosts();
  }
  const double small0 = s->diagnostics().total_small;
  run_to(*s, 0.75);  // the slowest mode decays at D pi^2 / H^2 = 13/s: to ~1e-4 of the step
  EXPECT_NEAR(s->diagnostics().total_small, small0, 1e-12 * small0);
  f.update_primitives();
  const std::vector<double> Phi = gf::interior_to_host(g, f.primitives(), gf::flow::wPhi);
  const std::vector<double> c = gf::interior_to_host(g, f.primitives(), gf::flow::wC);
  double cmin = 1, cmax = 0;
  for (size_t n = 0; n < c.size(); ++n)
    if (Phi[n] > 0.5) {
      cmin = std::min(cmin, c[n]);
      cmax = std::max(cmax, c[n]);
    }
  std::printf("remixing alone: c in [%.6f, %.6f] after 0.75 s\n", cmin, cmax);
  EXPECT_LT(cmax - cmin, 1e-3);
}

TEST(FlowRemixing, RemixingWithoutSegregationIsRejectedNamingTheKey) {
  try {
    build("lithostatic", {"segregation.remixing=true"});
    FAIL() << "remixing without segregation was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("segregation.remixing"), std::string::npos) << e.what();
  }
}

}  // namespace
