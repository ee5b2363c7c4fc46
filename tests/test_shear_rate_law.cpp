// The shear-rate segregation law (segregation.law = "shear_rate"): the objective shear rate of a
// velocity gradient (kernels/shear_rate.hpp) and of a grid's cells (flow/shear_rate.hpp), a bed at
// rest that does not segregate, and the exact steady profile of a sheared layer
// (cases/shear-rate-column.toml): with segregation speed S gamma_dot and remixing C_D dbar^2 gamma_dot
// the shear rate cancels face by face, so ln(1/c - 1) is linear in height with slope S / (C_D dbar^2)
// |g_hat_y| whatever gamma_dot(z), Phi(z) and T.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "column_profile.hpp"
#include "flow_test_util.hpp"
#include "kernels/segregation.hpp"
#include "kernels/shear_rate.hpp"
#include "mesh/embedded_boundary.hpp"
#include "physics/flow/shear_rate.hpp"

namespace {

using gf::Real;
using gf::test::build;
using gf::test::run_to;

TEST(ShearRateLaw, SimpleShearGivesItsRateRotationGivesExactlyZeroPureStrainTwiceItsRate) {
  const Real s = 0.37, w = 1.3, e = 0.21;
  EXPECT_DOUBLE_EQ(gf::deviatoric_shear_rate(0, s, 0, 0), s);   // u_x = s y
  EXPECT_DOUBLE_EQ(gf::deviatoric_shear_rate(0, 0, -s, 0), s);  // u_y = -s x: the rate is |s|
  EXPECT_EQ(gf::deviatoric_shear_rate(0, -w, w, 0), 0.0);       // rigid rotation at w
  EXPECT_EQ(gf::deviatoric_shear_rate(e, 0, 0, e), 0.0);        // isotropic expansion
  EXPECT_DOUBLE_EQ(gf::deviatoric_shear_rate(e, 0, 0, -e), 2 * e);  // pure strain
  // Simple shear is a pure strain at 45 degrees plus a rotation: adding a rotation changes nothing.
  EXPECT_DOUBLE_EQ(gf::deviatoric_shear_rate(0, s - w, w, 0), s);
  // Uniaxial compaction u_y = -e y: its deviator has the shear rate e.
  EXPECT_DOUBLE_EQ(gf::deviatoric_shear_rate(0, 0, 0, -e), e);
}

TEST(ShearRateLaw, SegregationSpeedPointsAlongGravityAndRemixingScalesWithTheRate) {
  const Real S = 3.6e-4, gam = 12.0;
  // A face whose normal points up (g_hat . n = -1): small grains cross it downward, q_n < 0.
  EXPECT_DOUBLE_EQ(gf::shear_rate_q_n(S, gam, -1.0), -S * gam);
  EXPECT_EQ(gf::shear_rate_q_n(S, 0.0, -1.0), 0.0);
  EXPECT_DOUBLE_EQ(gf::shear_rate_remixing_diffusivity(0.042 * 9e-6, gam), 0.042 * 9e-6 * gam);
  // No shear rate, no segregation flux, whatever the face's shares.
  EXPECT_EQ(gf::godunov_segregation_flux(0.1, 0.5, 0.6, 0.0, gf::shear_rate_q_n(S, 0.0, -1.0)), 0.0);
}

// A 16 x 16 grid of spacing 1/8 on [-1, 1]^2 in a drum of radius 0.875 filled below y = 0.5, with a
// velocity field u(x, y) given on every cell (vacuum cells hold u = 0, as the flow's primitives do;
// covered cells hold the field, as the drum wall's velocity). Returns the cells' shear rates.
template <class Field>
std::vector<double> drum_cell_rates(const Field& field, std::vector<int>& filled) {
  gf::Grid g;
  g.nx = g.ny = 16;
  g.x0 = g.y0 = -1;
  g.dx = g.dy = 0.125;
  gf::Boundaries bc;
  bc.lo[0] = bc.hi[0] = bc.lo[1] = bc.hi[1] = gf::BoundaryKind::Wall;
  const gf::EBGeometry eb = gf::build_circle_geometry(g, gf::CircleWall{0, 0, 0.875});
  auto kap = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), eb.kappa);
  gf::Array4 W("test_W", gf::flow::kNumPrim, g.nk(), g.nj(), g.ni());
  auto Wh = Kokkos::create_mirror_view(W);
  filled.assign(size_t(g.ni()) * g.nj(), 0);
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const Real x = g.xc(i), y = g.yc(j);
      const bool covered = kap(0, j, i) <= 0, material = !covered && y < 0.5;
      Real ux, uy;
      field(x, y, ux, uy);
      Wh(gf::flow::wPhi, 0, j, i) = material ? 0.6 : 0.0;
      Wh(gf::flow::wUx, 0, j, i) = material || covered ? ux : 0.0;
      Wh(gf::flow::wUy, 0, j, i) = material || covered ? uy : 0.0;
      filled[size_t(j) * g.ni() + i] = material && j >= g.ng && j < g.ng + g.ny && i >= g.ng && i < g.ng + g.nx;
    }
  Kokkos::deep_copy(W, Wh);
  gf::Array4 gam("test_gamma", 1, g.nk(), g.nj(), g.ni());
  gf::flow::cell_shear_rates(g, bc, W, 1e-6, eb.kappa, gam);
  auto gh = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), gam);
  std::vector<double> out(size_t(g.ni()) * g.nj());
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) out[size_t(j) * g.ni() + i] = gh(0, 0, j, i);
  return out;
}

// Every value below is exact in binary (spacing 1/8, rates powers of 2): central and one-sided
// differences of a linear field are exact, so the rigid rotation gives 0 bit for bit, next to the
// wall and at the free surface too.
TEST(ShearRateLaw, CellRatesOfARigidlyTurningDrumAreExactlyZeroAndOfSimpleShearExact) {
  std::vector<int> filled;
  const Real w = 2, s = 4;
  const auto rot = drum_cell_rates([w](Real x, Real y, Real& ux, Real& uy) { ux = -w * y; uy = w * x; }, filled);
  int n = 0;
  for (size_t c = 0; c < rot.size(); ++c) {
    EXPECT_EQ(rot[c], 0.0) << "cell " << c;
    n += filled[c];
  }
  EXPECT_GT(n, 100);
  const auto shear = drum_cell_rates([s](Real, Real y, Real& ux, Real& uy) { ux = s * y; uy = 0; }, filled);
  const auto strain = drum_cell_rates([s](Real x, Real y, Real& ux, Real& uy) { ux = s * x; uy = -s * y; }, filled);
  for (size_t c = 0; c < shear.size(); ++c) {
    if (!filled[c]) continue;
    EXPECT_EQ(shear[c], s) << "cell " << c;
    EXPECT_EQ(strain[c], 2 * s) << "cell " << c;
  }
}

// The lithostatic column at its discrete equilibrium, under the shear-rate law with remixing: the
// bed stays at rest (to round-off), so no grain moves: c = 0.5 in every cell, where a shear rate of
// 1e-8/s would have moved it by ~1e-11 at the top and bottom.
TEST(ShearRateLaw, BedAtRestDoesNotSegregate) {
  for (const char* pressure : {"flow.pressure=explicit", "flow.pressure=implicit"}) {
    auto s = build("lithostatic", {pressure, "initial.state=equilibrium", "initial.c=0.5", "segregation.enabled=true",
                                   "segregation.law=shear_rate", "segregation.remixing=true"});
    auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
    run_to(*s, 0.5);
    f.update_primitives();
    const gf::Grid g = f.state().grid;
    const std::vector<double> Phi = gf::interior_to_host(g, f.primitives(), gf::flow::wPhi);
    const std::vector<double> c = gf::interior_to_host(g, f.primitives(), gf::flow::wC);
    double dev = 0;
    int n = 0;
    for (size_t k = 0; k < c.size(); ++k)
      if (Phi[k] > 1e-6) {
        dev = std::max(dev, std::abs(c[k] - 0.5));
        ++n;
      }
    std::printf("bed at rest (%s), %lld steps: max |c - 0.5| %.2e over %d cells\n", pressure,
                static_cast<long long>(f.state().step), dev, n);
    EXPECT_GT(n, 0);
    EXPECT_LT(dev, 1e-14);
  }
}

struct LayerResult {
  gf::test::ColumnResult fit;
  double slope;
};

// The case's 4 x ny layer (2 cm between walls at -/+ wall_speed) to t = 1 s; the fitted slope of
// ln(1/c - 1) over all rows against S / (C_D dbar^2) (cases/shear-rate-column.toml). The layer must
// be sheared everywhere, and not uniformly (the profile does not care).
LayerResult run_layer(int ny, const std::string& pressure, double wall_speed = 0.1) {
  auto s = build("shear-rate-column", {"grid.ny=" + std::to_string(ny), "flow.pressure=" + pressure,
                                       "boundary.wall_velocity_ylo=" + std::to_string(-wall_speed),
                                       "boundary.wall_velocity_yhi=" + std::to_string(wall_speed)});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  const auto d0 = s->diagnostics();
  run_to(*s, 1.0);  // slowest remixing mode: D (pi^2 + Pe^2 / 4) / H^2 ~ 30/s at gamma_dot ~ 10/s
  const auto d1 = s->diagnostics();
  EXPECT_FALSE(f.check_state().has_value()) << *f.check_state();
  f.update_primitives();
  const gf::Grid g = f.state().grid;
  const std::vector<double> c = gf::interior_to_host(g, f.primitives(), gf::flow::wC);
  f.compute_shear_rates();
  const std::vector<double> gam = gf::interior_to_host(g, f.shear_rate(), 0);
  const double gamma_min = *std::min_element(gam.begin(), gam.end());
  const double gamma_max = *std::max_element(gam.begin(), gam.end());
  EXPECT_GT(gamma_min, 0.0);
  EXPECT_GT(gamma_max, 1.05 * gamma_min);
  LayerResult r;
  r.slope = gf::test::fit_log_odds_slope(g, c, g.ny - 1, r.fit);
  const double S = 0.02, CD = 0.042, dbar = 0.04;  // the case's values; gravity along -y: |g_hat_y| = 1
  const double exact = S / (CD * dbar * dbar);
  r.fit.slope_error = std::abs(r.slope / exact - 1);
  r.fit.mass_drift = gf::test::relative_drift(d0.total_mass, d1.total_mass);
  r.fit.small_drift = gf::test::relative_drift(d0.total_small, d1.total_small);
  std::printf("sheared layer 4x%d (%s, walls -/+%.2f m/s): slope %.3f /m against S/(C_D dbar^2) = %.3f /m (error "
              "%.3e), c %.4f .. %.4f, gamma_dot %.2f .. %.2f /s, mass drift %.1e, small mass drift %.1e\n",
              ny, pressure.c_str(), wall_speed, r.slope, exact, r.fit.slope_error, r.fit.c_bottom, r.fit.c_top,
              gamma_min, gamma_max, r.fit.mass_drift, r.fit.small_drift);
  return r;
}

template <int N>
void expect_layer_converges(const std::string& pressure, const int (&ny)[N], double min_order) {
  const std::string label = "sheared layer (" + pressure + ")";
  gf::test::expect_column_converges(label.c_str(), ny, min_order, 0.9, 0.1,
                                    [&](int n) { return run_layer(n, pressure).fit; });
}

TEST(ShearRateLaw, SteadyShearedLayerFollowsTheExactProfileExplicitPressure) {
  expect_layer_converges("explicit", {16, 32}, 1.8);
}

TEST(ShearRateLaw, SteadyShearedLayerFollowsTheExactProfileImplicitPressure) {
  expect_layer_converges("implicit", {16, 32, 64}, 1.0);
}

// The steady profile does not depend on how fast the layer shears: walls at twice the speed (twice
// the shear rate) give the exact slope too, within the 1% the convergence study reaches on 4x32. (Were
// the remixing to follow sqrt(T) at the fixed T instead, the slope would double with the shear rate.)
// The two slopes are not equal to round-off: the split segregation and remixing substeps leave an
// error of order gamma_dot dt in the steady state.
TEST(ShearRateLaw, SteadyShearedLayerSlopeDoesNotDependOnTheShearRate) {
  const double exact = 0.02 / (0.042 * 0.04 * 0.04);
  for (const double wall_speed : {0.1, 0.2}) EXPECT_NEAR(run_layer(32, "implicit", wall_speed).slope, exact, 0.01 * exact);
}

}  // namespace
