// Segregation with the flow frozen: the column's shocks and meeting time against MODEL.md 5.5, its
// convergence, the diffusive steady state (5.6), the tilted band against its 1D solution along g,
// and the bounds 0 <= phi <= Phi and small-particle mass under a 100x segregation constant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/errors.hpp"
#include "physics/segregation_scene.hpp"
#include "scenes/registry.hpp"
#include "verify/convergence.hpp"
#include "verify/exact_solutions.hpp"
#include "verify/segregation_band.hpp"

namespace {

using gf::Real;

constexpr Real kS0 = 1.5, kG = 9.81, kT = 4.6182e-3;

Real column_q() { return gf::verify::segregation_speed(kS0, kT, kG); }

// Column of height 1 along y, nx periodic columns across, walls at the bottom and top.
gf::SegregationSetup column_setup(int ny, Real c0, int nx = 2) {
  gf::SegregationSetup s;
  s.grid.nx = nx;
  s.grid.ny = ny;
  s.grid.dx = s.grid.dy = 1.0 / ny;
  s.bc.lo[1] = s.bc.hi[1] = gf::BoundaryKind::Wall;
  s.S0 = kS0;
  s.gx = 0;
  s.gy = -kG;
  s.T = [](Real, Real) { return kT; };
  s.Phi = [](Real, Real) { return Real(0.6); };
  s.c_initial = [c0](Real, Real) { return c0; };
  return s;
}

void run_to(gf::Scene& scene, Real t_end) {
  while (scene.state().time < t_end - 1e-12) scene.advance(std::min(scene.stable_dt(), t_end - scene.state().time));
}

// Heights where the profile of the first column crosses `level`, by linear interpolation between
// cell centres: the first crossing seen from the bottom and the first seen from the top.
struct Crossings {
  Real from_bottom, from_top;
};
Crossings crossings(const gf::SegregationScene& scene, Real level) {
  const gf::Grid& g = scene.state().grid;
  const std::vector<double> c = scene.c_host();
  auto at = [&](int j) { return c[size_t(j) * g.nx]; };
  auto z = [&](int j) { return (j + 0.5) * g.dy; };
  Crossings out{-1, -1};
  for (int j = 1; j < g.ny && out.from_bottom < 0; ++j)
    if (at(j) < level) out.from_bottom = z(j - 1) + (at(j - 1) - level) / (at(j - 1) - at(j)) * g.dy;
  for (int j = g.ny - 2; j >= 0 && out.from_top < 0; --j)
    if (at(j) > level) out.from_top = z(j) + (at(j) - level) / (at(j) - at(j + 1)) * g.dy;
  return out;
}

// Least-squares line z = a + b t through (t_m, z_m).
struct Line {
  Real a, b;
};
Line fit_line(const std::vector<Real>& t, const std::vector<Real>& z) {
  const Real n = Real(t.size());
  Real st = 0, sz = 0, stt = 0, stz = 0;
  for (size_t m = 0; m < t.size(); ++m) {
    st += t[m];
    sz += z[m];
    stt += t[m] * t[m];
    stz += t[m] * z[m];
  }
  const Real b = (n * stz - st * sz) / (n * stt - st * st);
  return {(sz - b * st) / n, b};
}

bool has_plateau(const gf::SegregationScene& scene, Real c0) {
  const std::vector<double> c = scene.c_host();
  return std::any_of(c.begin(), c.end(), [&](double v) { return std::fabs(v - c0) < 0.02; });
}

}  // namespace

TEST(SegregationColumn, ShockPositionsMeetingTimeAndFinalInterface) {
  const int n = 128;
  const Real c0 = 0.4, H = 1, h = H / n, q = column_q();
  const gf::verify::SegregationColumn exact(H, q, c0);
  gf::SegregationScene scene(column_setup(n, c0));
  // Shocks in flight: the lower one (1 | c0) crosses (1 + c0)/2, the upper one (c0 | 0) crosses c0/2.
  std::vector<Real> times, lowers, uppers;
  for (Real t = 0.1; t < 0.85; t += 0.1) {
    run_to(scene, t);
    const Real lower = crossings(scene, 0.5 * (1 + c0)).from_bottom, upper = crossings(scene, 0.5 * c0).from_top;
    std::printf("column t=%.2f lower %.5f (exact %.5f) upper %.5f (exact %.5f), h = %.5f\n", t, lower,
                exact.lower_shock(t), upper, exact.upper_shock(t), h);
    EXPECT_NEAR(lower, exact.lower_shock(t), 0.5 * h) << "t = " << t;
    EXPECT_NEAR(upper, exact.upper_shock(t), 0.5 * h) << "t = " << t;
    times.push_back(t);
    lowers.push_back(lower);
    uppers.push_back(upper);
  }
  // Shock speeds q c0 and -q (1 - c0); the fitted trajectories meet at H/q.
  const Line lo = fit_line(times, lowers), up = fit_line(times, uppers);
  const Real meeting = (up.a - lo.a) / (lo.b - up.b);
  std::printf("column speeds %.5f (exact %.5f), %.5f (exact %.5f); meeting %.5f (exact %.5f), h/q = %.5f\n", lo.b,
              q * c0, up.b, -q * (1 - c0), meeting, exact.meeting_time(), h / q);
  EXPECT_NEAR(lo.b, q * c0, 0.01 * q * c0);
  EXPECT_NEAR(up.b, -q * (1 - c0), 0.01 * q * (1 - c0));
  EXPECT_NEAR(meeting, exact.meeting_time(), h / q);
  // The mixed plateau is still there 4 cells' travel before the meeting and gone 1 cell after.
  run_to(scene, exact.meeting_time() - 4 * h / q);
  EXPECT_TRUE(has_plateau(scene, c0));
  run_to(scene, exact.meeting_time() + h / q);
  EXPECT_FALSE(has_plateau(scene, c0));
  // Afterwards the 1 | 0 shock sits at c0 H and stays sharp: pure phases to round-off two cells away.
  run_to(scene, 1.5 * exact.meeting_time());
  const Real interface = crossings(scene, 0.5).from_bottom;
  std::printf("column final interface %.5f (exact %.5f)\n", interface, c0 * H);
  EXPECT_NEAR(interface, c0 * H, 0.5 * h);
  const std::vector<double> c = scene.c_host();
  for (int j = 0; j < n; ++j) {
    const Real z = (j + 0.5) * h;
    if (std::fabs(z - c0 * H) > 2 * h) {
      EXPECT_NEAR(c[size_t(j) * 2], z < c0 * H ? 1.0 : 0.0, 1e-10) << "z = " << z;
    }
  }
}

TEST(SegregationColumn, VerifyCaseConvergesAtFirstOrderOverFourLevels) {
  gf::VerifyOptions opt;
  opt.name = "segregation-column";
  opt.levels = 4;
  const auto rows = gf::run_convergence(opt);
  ASSERT_EQ(rows.size(), 4u);
  std::printf("%s", gf::format_table(opt.name, rows).c_str());
  for (size_t l = 1; l < rows.size(); ++l) EXPECT_GE(rows[l].order_l1, 0.8) << "level " << l;
  // Each shock is smeared over a few cells: the L1 error per unit height is a few h.
  EXPECT_LT(rows.back().l1, 5.0 / rows.back().ny);
}

TEST(SegregationColumn, ClosedColumnConservesSmallParticleMass) {
  for (Real D : {0.0, 0.05}) {
    // 32 columns across: square, so the multigrid of the remixing solve coarsens fully.
    gf::SegregationSetup s = column_setup(32, 0.3, 32);
    s.diffusivity = D;
    gf::SegregationScene scene(s);
    const Real m0 = scene.diagnostics().total_small;
    EXPECT_NEAR(m0, 0.3 * 0.6, 1e-14);  // c0 Phi times the area
    run_to(scene, 1.5);
    const Real m1 = scene.diagnostics().total_small;
    std::printf("closed column D=%.2f: small mass relative change %.2e\n", D, std::fabs(m1 - m0) / m0);
    EXPECT_LE(std::fabs(m1 - m0), 1e-12 * m0) << "D = " << D;
  }
}

namespace {

// A hostile closed or periodic 2D setup: S0 raised 100x, Phi with jumps and vacuum, T with a cold
// region, a random initial share with pure patches.
gf::SegregationSetup hostile_setup(bool closed, Real D) {
  gf::SegregationSetup s;
  s.grid.nx = 40;
  s.grid.ny = 32;
  s.grid.dx = s.grid.dy = 1.0 / 32;
  if (closed) {
    for (int d = 0; d < 2; ++d) s.bc.lo[d] = s.bc.hi[d] = gf::BoundaryKind::Wall;
    s.gx = 3.1;
    s.gy = -9.3;
    // Blocks of different packing and a vacuum corner.
    s.Phi = [](Real x, Real y) {
      if (x > 0.9 && y > 0.6) return Real(0);
      return (int(4 * x) + int(4 * y)) % 2 == 0 ? Real(0.62) : Real(0.31);
    };
  } else {
    // Periodic with a velocity along x: Phi may vary in y only (Phi u divergence-free), incl. vacuum.
    s.gx = 4.0;
    s.gy = -8.0;
    s.ux = 0.7;
    s.Phi = [](Real, Real y) {
      return y < 0.2 ? Real(0.6) : (y < 0.35 ? Real(0) : (y < 0.7 ? Real(0.15) : Real(0.64)));
    };
  }
  s.S0 = 100 * kS0;
  s.T = [](Real x, Real y) { return x < 0.3 ? Real(0) : kT * (1 + std::sin(7 * x) * std::cos(5 * y)); };
  s.c_initial = [](Real x, Real y) {
    const unsigned h = unsigned(997 * int(37 * x) + 131 * int(29 * y));
    const Real r = Real((h * 2654435761u) % 1000u) / 999;
    return r < 0.25 ? Real(0) : (r > 0.75 ? Real(1) : r);
  };
  s.subsamples = 1;
  s.diffusivity = D;
  return s;
}

// Scans every cell after every step: phi >= -1e-14 and phi <= Phi (1 + 1e-14); returns the worst
// violations seen and the relative mass change.
struct BoundsReport {
  Real worst_low = 0, worst_high = 0, mass_change = 0;
  long long cells_checked = 0;
};
BoundsReport scan_run(const gf::SegregationSetup& s, int steps) {
  gf::SegregationScene scene(s);
  const std::vector<double> Phi = scene.Phi_host();
  const Real m0 = scene.diagnostics().total_small;
  BoundsReport r;
  for (int n = 0; n < steps; ++n) {
    scene.advance(scene.stable_dt());
    const std::vector<double> phi = gf::interior_to_host(scene.state().grid, scene.state().U, 0);
    for (size_t m = 0; m < phi.size(); ++m) {
      r.worst_low = std::min(r.worst_low, Real(phi[m]));
      r.worst_high = std::max(r.worst_high, Real(phi[m] - Phi[m] * (1 + 1e-14)) + Real(0));
      if (Phi[m] == 0) {
        EXPECT_EQ(phi[m], 0.0) << "vacuum cell " << m << " at step " << n;
      }
      ++r.cells_checked;
    }
  }
  r.mass_change = std::fabs(scene.diagnostics().total_small - m0) / m0;
  return r;
}

}  // namespace

TEST(SegregationBounds, EveryCellEveryStepWithS0Raised100x) {
  for (bool closed : {true, false}) {
    for (Real D : {0.0, 0.02}) {
      const BoundsReport r = scan_run(hostile_setup(closed, D), 150);
      std::printf("bounds %s D=%.2f: min phi %.3e, max phi - Phi(1+1e-14) %.3e, mass change %.2e (%lld cells)\n",
                  closed ? "closed" : "periodic+u", D, r.worst_low, r.worst_high, r.mass_change, r.cells_checked);
      EXPECT_GE(r.worst_low, -1e-14);
      EXPECT_LE(r.worst_high, 0.0);
      EXPECT_LE(r.mass_change, 1e-12);
    }
  }
}

TEST(SegregationTilted, ConvergesToTheOneDimensionalSolutionAlongG) {
  const std::string file = gf::find_case_file("segregation-tilted");
  double prev = 0;
  for (int n : {32, 64, 128}) {
    const std::string sn = std::to_string(n);
    const gf::LoadedCase lc = gf::load_case(file, {"grid.nx=" + sn, "grid.ny=" + sn, "output.enabled=false"});
    auto scene = lc.scene->build(lc.params);
    run_to(*scene, lc.params.real("time.t_end"));
    const double l1 = scene->error_vs_exact()->l1;
    std::printf("tilted N=%d: L1 %.4e%s", n, l1, prev > 0 ? "" : "\n");
    if (prev > 0) {
      const double order = std::log2(prev / l1);
      std::printf(" order %.3f\n", order);
      EXPECT_GE(order, 0.8) << "N = " << n;
    }
    prev = l1;
  }
  EXPECT_LT(prev, 1e-2);
}

TEST(SegregationTilted, MovingLayersMatchTheTranslatedSolution) {
  // A uniform velocity translates the exact solution; periodic boundaries keep it exact.
  const std::string file = gf::find_case_file("segregation-tilted");
  double l1[2];
  for (int m = 0; m < 2; ++m) {
    const std::string sn = std::to_string(32 << m);
    const gf::LoadedCase lc = gf::load_case(
        file, {"grid.nx=" + sn, "grid.ny=" + sn, "output.enabled=false", "segregation.velocity=[0.8, -0.5]"});
    auto scene = lc.scene->build(lc.params);
    run_to(*scene, lc.params.real("time.t_end"));
    l1[m] = scene->error_vs_exact()->l1;
  }
  std::printf("tilted with u: L1 %.4e -> %.4e, order %.3f\n", l1[0], l1[1], std::log2(l1[0] / l1[1]));
  EXPECT_GE(std::log2(l1[0] / l1[1]), 0.8);
  EXPECT_LT(l1[1], 2.5e-2);
}

TEST(SegregationDiffusive, SteadyProfileErrorSmallAndDecreasing) {
  const std::string file = gf::find_case_file("segregation-diffusive");
  double l1[2];
  for (int m = 0; m < 2; ++m) {
    const std::string sn = std::to_string(16 << m);
    // t_end 3 s instead of the case's 4: the L1 error is then within 1% of its steady value.
    const gf::LoadedCase lc =
        gf::load_case(file, {"grid.nx=" + sn, "grid.ny=" + sn, "output.enabled=false", "time.t_end=3"});
    auto scene = lc.scene->build(lc.params);
    const Real m0 = scene->diagnostics().total_small;
    run_to(*scene, lc.params.real("time.t_end"));
    l1[m] = scene->error_vs_exact()->l1;
    EXPECT_LE(std::fabs(scene->diagnostics().total_small - m0), 1e-12 * m0);
  }
  std::printf("diffusive steady state: L1 %.4e -> %.4e, order %.3f\n", l1[0], l1[1], std::log2(l1[0] / l1[1]));
  EXPECT_LT(l1[0], 1e-2);
  EXPECT_LT(l1[1], 4e-3);
  EXPECT_GE(std::log2(l1[0] / l1[1]), 0.8);
}

TEST(SegregationBand, ExactSolutionConservesTheBandAndIsMonotoneAcrossTheFan) {
  const Real L = 1 / std::sqrt(5.0), w = 0.3 * L, q = 1.3;
  const gf::verify::SegregationBand band(L, w, q, 0.05);
  for (Real t : {0.0, 0.3 * band.valid_until(), band.valid_until()}) {
    // Mass per period (midpoint rule on a fine grid; exact up to the two jumps' cells) is w.
    const int m = 200000;
    Real mass = 0;
    for (int k = 0; k < m; ++k) mass += band.c(0.05 + (k + 0.5) * L / m, t) * L / m;
    EXPECT_NEAR(mass, w, 2 * L / m) << "t = " << t;
    // Periodic.
    EXPECT_DOUBLE_EQ(band.c(0.123, t), band.c(0.123 + 3 * L, t));
  }
  const Real t = 0.5 * band.valid_until();
  EXPECT_DOUBLE_EQ(band.c(0.05, t), 0.5);                    // centre of the fan
  EXPECT_DOUBLE_EQ(band.c(0.05 + 0.5 * q * t, t), 0.75);     // f'(c) = q (2c - 1) = (s - s1)/t
  EXPECT_DOUBLE_EQ(band.c(0.05 - 0.5 * q * t, t), 0.25);
  EXPECT_EQ(band.c(0.05 + w - 1e-9, t), 1.0);                // stationary upper shock
  EXPECT_EQ(band.c(0.05 + w + 1e-9, t), 0.0);
  EXPECT_THROW(band.c(0.1, 1.01 * band.valid_until()), gf::InputError);
}

TEST(SegregationScene, RejectsSetupsItCannotKeepInBounds) {
  gf::SegregationSetup s = column_setup(16, 0.5);
  s.cfl = 0.6;
  EXPECT_THROW(gf::SegregationScene{s}, gf::InputError);
  s = column_setup(16, 0.5);
  s.uy = 0.1;  // flow into the bottom wall: Phi u is not divergence-free
  EXPECT_THROW(gf::SegregationScene{s}, gf::InputError);
  s = column_setup(16, 0.5);
  s.ux = 0.1;  // along the walls: fine
  EXPECT_NO_THROW(gf::SegregationScene{s});
}
