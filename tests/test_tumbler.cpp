// The tumbler on a coarse grid for a short time, with either pressure step: the embedded drum wall keeps
// mass and small-particle mass to round-off, bounds hold in every cell at every step, and the moving wall
// drags the bed.
#include <gtest/gtest.h>

#include <string>

#include <algorithm>
#include <cmath>

#include "physics/flow/flow_scene.hpp"
#include "physics/run_loop.hpp"
#include "scenes/registry.hpp"

namespace {

using gf::Real;
using Tumbler = gf::FlowScene<true>;

// Both pressure steps, each named (whatever the case file takes).
constexpr const char* kSchemes[] = {"flow.pressure=explicit", "flow.pressure=implicit"};

std::unique_ptr<gf::Scene> build_tumbler(std::vector<std::string> sets) {
  sets.push_back("output.enabled=false");
  const gf::LoadedCase lc = gf::load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/tumbler.toml", sets);
  return lc.scene->build(lc.params);
}

// Runs to t_end scanning bounds after every step; returns the number of bad cells seen.
int run_scanning(Tumbler& s, double t_end) {
  const gf::Material mat = s.setup().material;
  const gf::Array3 kap = s.geometry().kappa;
  int bad_total = 0;
  while (s.state().time < t_end - 1e-12) {
    s.advance(std::min(s.stable_dt(), t_end - s.state().time));
    s.update_primitives();
    const gf::Array4 U = s.state().U, W = s.primitives();
    int bad = 0;
    gf::par_reduce("tumbler_scan", s.state().grid.interior(), KOKKOS_LAMBDA(int k, int j, int i, int& n) {
      const Real Phi = U(gf::flow::kPhi, k, j, i), phi = U(gf::flow::kSmall, k, j, i), T = W(gf::flow::wT, k, j, i);
      if (kap(k, j, i) <= 0) {
        if (Phi != 0 || phi != 0) ++n;  // no mass in covered cells
        return;
      }
      if (!(Phi >= 0) || !(Phi < gf::phimax(W(gf::flow::wC, k, j, i), mat.packing)) || !(T >= 0) ||
          !(phi >= 0) || !(phi <= Phi * (1 + 1e-14)))
        ++n;
    }, Kokkos::Sum<int>(bad));
    bad_total += bad;
    if (bad) break;
  }
  return bad_total;
}


// Median over the deep bed (below y = -0.3 R, r > 0.3 R, Phi > 0.6, uncut cells) of the speed over
// the drum's |omega| r.
double deep_bed_speed_ratio(Tumbler& s) {
  s.update_primitives();
  const auto& g = s.state().grid;
  auto W = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), s.primitives());
  auto kap = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), s.geometry().kappa);
  const Real om = std::abs(s.setup().omega), R = s.setup().drum_wall.R;
  std::vector<double> ratio;
  for (int j = g.ng; j < g.ng + g.ny; ++j)
    for (int i = g.ng; i < g.ng + g.nx; ++i) {
      const Real x = g.xc(i), y = g.yc(j), r = std::hypot(x, y);
      if (kap(0, j, i) < 1 || W(gf::flow::wPhi, 0, j, i) < 0.6 || y > -0.3 * R || r < 0.3 * R) continue;
      ratio.push_back(std::hypot(W(gf::flow::wUx, 0, j, i), W(gf::flow::wUy, 0, j, i)) / (om * r));
    }
  EXPECT_GT(ratio.size(), 10u);
  if (ratio.empty()) return -1;
  std::sort(ratio.begin(), ratio.end());
  std::printf("  median over %zu deep cells\n", ratio.size());
  return ratio[ratio.size() / 2];
}

// Runs to t_end scanning bounds every step, then checks mass and small mass to 1e-12.
void run_bounded_and_conservative(Tumbler& s, double t_end) {
  const auto d0 = s.diagnostics();
  ASSERT_EQ(run_scanning(s, t_end), 0);
  const auto d1 = s.diagnostics();
  EXPECT_NEAR(d1.total_mass, d0.total_mass, 1e-12 * d0.total_mass);
  EXPECT_NEAR(d1.total_small, d0.total_small, 1e-12 * d0.total_small);
}

// The run loop's way (granflow run): a rejected step (bounds, a failed solve) is taken again from the
// last good state with half the step, up to four times; every accepted step keeps the bounds. Then
// mass and small mass to 1e-12. Returns the number of rejected steps.
long long run_with_retries(gf::Scene& s, double t_end) {
  const auto d0 = s.diagnostics();
  gf::RunControl ctl;
  ctl.t_end = t_end;
  ctl.write_output = false;
  ctl.progress = false;
  ctl.step_retries = 4;
  const gf::RunSummary r = gf::run_scene(s, ctl);
  const auto d1 = s.diagnostics();
  EXPECT_NEAR(d1.total_mass, d0.total_mass, 1e-12 * d0.total_mass);
  EXPECT_NEAR(d1.total_small, d0.total_small, 1e-12 * d0.total_small);
  std::printf("  %lld steps, %lld rejected\n", r.steps, r.rejected_steps);
  return r.rejected_steps;
}

// The n x n drum to t_end with the given pressure step: bounds every step, mass and small mass to
// 1e-12, and below the flowing layer the bed turning with the drum (speed / (|omega| r) close to 1).
void expect_dragged_drum(const char* pressure, int n, double t_end) {
  SCOPED_TRACE(pressure);
  const std::string cells = std::to_string(n);
  auto sp = build_tumbler({pressure, "grid.nx=" + cells, "grid.ny=" + cells});
  auto& s = dynamic_cast<Tumbler&>(*sp);
  run_bounded_and_conservative(s, t_end);
  if (::testing::Test::HasFatalFailure()) return;
  const double median = deep_bed_speed_ratio(s);
  std::printf("tumbler %dx%d, %s, t = %g s (%lld steps): bed speed / drum speed %.3f\n", n, n, pressure, t_end,
              static_cast<long long>(s.state().step), median);
  EXPECT_NEAR(median, 1.0, 0.1);
}

}  // namespace

TEST(Tumbler, CoarseDrumConservesMassKeepsBoundsAndTheWallDragsTheBed) {
  for (const char* pressure : kSchemes) expect_dragged_drum(pressure, 24, 0.3);
}

// A few seconds of the coarsest tumbler: 2 s (a tenth of a turn, the surface past the
// repose angle and flowing), bounds every step, mass and small mass to 1e-12, and the bed below the
// flowing layer still turning with the drum.
TEST(Tumbler, CoarsestDrumForTwoSecondsStaysBoundedConservativeAndDragged) {
  for (const char* pressure : kSchemes) expect_dragged_drum(pressure, 16, 2.0);
}

// The shear-rate segregation law with its remixing (as cases/tumbler-shear-rate.toml sets them, but
// segregating 28x faster than 2 mm / 4 mm beads: S = 1 cm, so that the flowing layer sorts within the
// first 2 s) on the coarsest drum with either pressure step: bounds every step, mass and small mass to
// 1e-12, and c leaves 0.5 in the bed while the bed still turns with the drum.
TEST(Tumbler, ShearRateLawStaysBoundedConservativeAndSegregates) {
  for (const char* pressure : kSchemes) {
    SCOPED_TRACE(pressure);
    auto sp = build_tumbler({pressure, "grid.nx=16", "grid.ny=16", "segregation.law=shear_rate",
                             "segregation.shear_rate_coefficient=0.01", "segregation.remixing=true",
                             "segregation.grain_diameter=0.003"});
    auto& s = dynamic_cast<Tumbler&>(*sp);
    run_bounded_and_conservative(s, 2.0);
    if (::testing::Test::HasFatalFailure()) return;
    s.update_primitives();
    const std::vector<double> Phi = gf::interior_to_host(s.state().grid, s.primitives(), gf::flow::wPhi);
    const std::vector<double> c = gf::interior_to_host(s.state().grid, s.primitives(), gf::flow::wC);
    double dev = 0;
    for (size_t k = 0; k < c.size(); ++k)
      if (Phi[k] > 0.5) dev = std::max(dev, std::abs(c[k] - 0.5));
    std::printf("tumbler 16x16 shear-rate law, %s, 2 s: max |c - 0.5| %.3f in the bed\n", pressure, dev);
    EXPECT_GT(dev, 0.01);  // the law acts at all (the explicit drum starts flowing later: it sorts least)
    EXPECT_NEAR(deep_bed_speed_ratio(s), 1.0, 0.1);
  }
}

// Coulomb wall: without friction (mu = 0) the drum slides past the bed, which stays at rest; with
// mu = 0.5 the traction needed to spin the bed up (within 0.1 s) is far below mu p, so it sticks like no-slip.
// Bounds and conservation as for no-slip.
TEST(Tumbler, CoulombWallSlidesWithoutFrictionAndSticksWithIt) {
  for (const char* pressure : kSchemes) {
    SCOPED_TRACE(pressure);
    for (const char* mu : {"tumbler.wall_friction_coefficient=0", "tumbler.wall_friction_coefficient=0.5"}) {
      auto sp = build_tumbler({pressure, "grid.nx=24", "grid.ny=24", "tumbler.wall_friction=coulomb", mu});
      auto& s = dynamic_cast<Tumbler&>(*sp);
      SCOPED_TRACE(mu);
      run_bounded_and_conservative(s, 0.1);
      if (HasFatalFailure()) return;
      const double median = deep_bed_speed_ratio(s);
      std::printf("coulomb wall, %s, %s, t = 0.1 s: bed speed / drum speed %.3f\n", pressure, mu, median);
      if (std::string(mu).back() == '0') {
        EXPECT_LT(median, 0.1) << mu;
      } else {
        EXPECT_NEAR(median, 1.0, 0.1) << mu;
      }
    }
  }
}

// The coarsest grid the case accepts starts from rest with either wall: its first steps (the bed at
// rest, the wall already turning) are the hardest solves of a run. The Coulomb wall's first step took
// 429 CG iterations at 16x16, over the former limit of 400.
TEST(Tumbler, CoarsestGridStartsWithEitherWall) {
  for (const char* pressure : kSchemes) {
    SCOPED_TRACE(pressure);
    for (const char* wall : {"tumbler.wall_friction=noslip", "tumbler.wall_friction=coulomb"}) {
      auto sp = build_tumbler({pressure, "grid.nx=16", "grid.ny=16", wall});
      auto& s = dynamic_cast<Tumbler&>(*sp);
      SCOPED_TRACE(wall);
      run_bounded_and_conservative(s, 0.01);
    }
  }
}

// Ten times the paper's rotation rate and a hundred times its segregation. The implicit step's limit
// counts the wall's speed in the cut cells (without it the first step from rest can empty a cut cell).
TEST(Tumbler, ExtremeVariantFastRotationAndStrongSegregationStaysBoundedAndConservative) {
  for (const char* pressure : kSchemes) {
    SCOPED_TRACE(pressure);
    auto sp = build_tumbler({pressure, "grid.nx=24", "grid.ny=24", "tumbler.rotation_rps=0.5", "segregation.S0=15"});
    run_bounded_and_conservative(dynamic_cast<Tumbler&>(*sp), 0.2);
  }
}

namespace {
// Mass-weighted mean distance of the material from the drum axis.
double mean_radius(Tumbler& s) {
  const auto& g = s.state().grid;
  auto U = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), s.state().U);
  auto kap = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), s.geometry().kappa);
  double m = 0, mr = 0;
  for (int j = g.ng; j < g.ng + g.ny; ++j)
    for (int i = g.ng; i < g.ng + g.nx; ++i) {
      const double w = kap(0, j, i) * U(gf::flow::kPhi, 0, j, i);
      m += w;
      mr += w * std::hypot(g.xc(i), g.yc(j));
    }
  return mr / m;
}
}  // namespace

// The centrifuging case: at 10 rev/s the centrifugal acceleration (~200 m/s^2) beats gravity
// twenty times over, the bed is thrown against the wall and must stay bounded and conservative there.
// The implicit step takes a few steps again smaller (the run loop's retries, as granflow run), and
// needs the wall's speed in its step limit (the bed is at rest at t = 0, so without it the first
// step would ignore the turning wall).
TEST(Tumbler, CentrifugingAt10RevPerSecondPressesTheBedToTheWall) {
  for (const char* pressure : kSchemes) {
    SCOPED_TRACE(pressure);
    auto sp = build_tumbler({pressure, "grid.nx=24", "grid.ny=24", "tumbler.rotation_rps=10"});
    auto& s = dynamic_cast<Tumbler&>(*sp);
    const auto d0 = s.diagnostics();
    const double r0 = mean_radius(s);
    if (pressure == kSchemes[0]) {
      ASSERT_EQ(run_scanning(s, 0.1), 0);
    } else {
      run_with_retries(s, 0.1);
    }
    const auto d1 = s.diagnostics();
    EXPECT_NEAR(d1.total_mass, d0.total_mass, 1e-12 * d0.total_mass);
    EXPECT_NEAR(d1.total_small, d0.total_small, 1e-12 * d0.total_small);
    const double r1 = mean_radius(s);
    std::printf("centrifuging, %s: mean radius of the material %.4f -> %.4f m (R = %.3f m)\n", pressure, r0, r1,
                s.setup().drum_wall.R);
    EXPECT_GT(r1, r0);
  }
}
