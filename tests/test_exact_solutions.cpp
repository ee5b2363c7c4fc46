#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.hpp"
#include "physics_fixtures.hpp"
#include "verify/exact_solutions.hpp"

using gf::Real;
using gf::test::rel_diff;
namespace gv = gf::verify;

// The column solution keeps the mass of small particles: int c dz = c0 H at all times. The midpoint
// sum has at most two discontinuities, so its error is at most 2 H / n.
TEST(ExactSolutions, SegregationColumnConservesMass) {
  for (Real c0 : {0.1, 0.5, 0.8}) {
    const gv::SegregationColumn col(0.1, 0.05, c0);
    for (Real f : {0.0, 0.2, 0.5, 0.99, 1.0, 1.5, 10.0}) {
      const Real t = f * col.meeting_time();
      const int n = 100000;
      Real mass = 0;
      for (int i = 0; i < n; ++i) mass += col.c((i + 0.5) * col.H / n, t) * col.H / n;
      EXPECT_NEAR(mass, c0 * col.H, 2 * col.H / n) << "c0 " << c0 << " t " << t;
    }
  }
}

// Shock speeds satisfy Rankine-Hugoniot for f(c) = -q c (1 - c), and the states are pure/mixed/pure.
TEST(ExactSolutions, SegregationColumnShocksSatisfyRankineHugoniot) {
  const Real H = 0.1, q = 0.05, c0 = 0.3;
  const gv::SegregationColumn col(H, q, c0);
  auto f = [&](Real c) { return -q * c * (1 - c); };
  const Real t = 0.4 * col.meeting_time(), dt = 1e-3;
  const Real lower_speed = (col.lower_shock(t + dt) - col.lower_shock(t - dt)) / (2 * dt);
  const Real upper_speed = (col.upper_shock(t + dt) - col.upper_shock(t - dt)) / (2 * dt);
  EXPECT_NEAR(lower_speed, (f(c0) - f(1)) / (c0 - 1), 1e-12);
  EXPECT_NEAR(upper_speed, (f(0) - f(c0)) / (0 - c0), 1e-12);
  EXPECT_EQ(col.c(0.5 * col.lower_shock(t), t), 1.0);
  EXPECT_EQ(col.c(0.5 * (col.lower_shock(t) + col.upper_shock(t)), t), c0);
  EXPECT_EQ(col.c(0.5 * (col.upper_shock(t) + H), t), 0.0);
  // They meet at t = H/q at height c0 H, and the interface stays there.
  EXPECT_NEAR(col.lower_shock(col.meeting_time() * (1 - 1e-12)), c0 * H, 1e-12);
  EXPECT_NEAR(col.upper_shock(col.meeting_time() * (1 - 1e-12)), c0 * H, 1e-12);
  EXPECT_EQ(col.c(c0 * H * 0.999, 5 * col.meeting_time()), 1.0);
  EXPECT_EQ(col.c(c0 * H * 1.001, 5 * col.meeting_time()), 0.0);
  EXPECT_THROW(gv::SegregationColumn(0.1, 0.0, 0.3), gf::InputError);
  EXPECT_THROW(gv::SegregationColumn(0.1, 0.05, 1.3), gf::InputError);
}

// The diffusive steady state holds the mass c0 H, solves -q c (1 - c) - D c' = 0, and approaches
// the sharp steady interface at c0 H as Pe grows.
TEST(ExactSolutions, DiffusiveSteadyStateMassBalanceAndOde) {
  const Real H = 0.1, q = 0.05;
  for (Real c0 : {0.2, 0.5, 0.7}) {
    for (Real Pe : {1e-3, 1.0, 10.0, 200.0}) {
      const Real D = q * H / Pe;
      auto c = [&](Real z) { return gv::diffusive_steady_c(z, H, q, D, c0); };
      const int n = 20000;  // Simpson
      Real mass = c(0) + c(H);
      for (int i = 1; i < n; ++i) mass += (i % 2 ? 4 : 2) * c(i * H / n);
      mass *= H / n / 3;
      EXPECT_LT(rel_diff(mass, c0 * H), 1e-9) << "c0 " << c0 << " Pe " << Pe;
      for (Real z : {0.1 * H, c0 * H, 0.9 * H}) {
        const Real dz = 1e-6 * H;
        const Real dcdz = (c(z + dz) - c(z - dz)) / (2 * dz);
        EXPECT_NEAR(-q * c(z) * (1 - c(z)) - D * dcdz, 0.0, 1e-7 * q) << "Pe " << Pe << " z " << z;
      }
    }
    EXPECT_GT(gv::diffusive_steady_c(0.98 * c0 * H, H, q, q * H / 1e4, c0), 0.99);
    EXPECT_LT(gv::diffusive_steady_c(1.02 * c0 * H, H, q, q * H / 1e4, c0), 0.01);
    EXPECT_TRUE(std::isfinite(gv::diffusive_steady_c(H, H, q, q * H / 1e6, c0)));
  }
  EXPECT_THROW(gv::diffusive_steady_c(0.0, H, q, 0.0, 0.5), gf::InputError);
}

// Haff and yield cooling solve their ODEs (checked by central differences).
TEST(ExactSolutions, CoolingSolutionsSolveTheirOdes) {
  const gf::Material m = gf::test::tumbler_material();
  const Real G = 20.0, Phi = 0.62, p_y = gf::p_yield(Phi, G, m), T_i = 0.03;
  const Real a = m.eps0 * G, b = m.eps0 * p_y / Phi;
  const Real t_star = gv::yield_extinction_time(T_i, G, p_y, Phi, m);
  for (Real f : {0.1, 0.5, 0.9}) {
    const Real t = f * t_star, h = 1e-6 * t_star;
    const Real T = gv::haff_temperature(t, T_i, G, m);
    const Real dT = (gv::haff_temperature(t + h, T_i, G, m) - gv::haff_temperature(t - h, T_i, G, m)) / (2 * h);
    EXPECT_LT(rel_diff(dT, -a * std::pow(T, 1.5)), 1e-7);
    const Real Ty = gv::yield_cooling_temperature(t, T_i, G, p_y, Phi, m);
    const Real dTy = (gv::yield_cooling_temperature(t + h, T_i, G, p_y, Phi, m) -
                      gv::yield_cooling_temperature(t - h, T_i, G, p_y, Phi, m)) / (2 * h);
    EXPECT_LT(rel_diff(dTy, -a * std::pow(Ty, 1.5) - b * std::sqrt(Ty)), 1e-7);
  }
  EXPECT_LT(rel_diff(gv::yield_cooling_temperature(0.0, T_i, G, p_y, Phi, m), T_i), 1e-14);
  EXPECT_GT(gv::yield_cooling_temperature(t_star * (1 - 1e-6), T_i, G, p_y, Phi, m), 0.0);
  EXPECT_EQ(gv::yield_cooling_temperature(t_star * (1 + 1e-12), T_i, G, p_y, Phi, m), 0.0);
}

// Simple shear: at the exact T the closures balance heating and dissipation, and tau/p equals
// sqrt(2 eta0 eps0 / 3) = 0.445 (MODEL section 1), with and without yield pressure.
TEST(ExactSolutions, SimpleShearBalanceAndStressRatio) {
  const gf::Material m = gf::test::tumbler_material();
  const gf::Regularisation none{0};
  EXPECT_NEAR(gv::simple_shear_stress_ratio(m), 0.445, 5e-4);
  for (Real gamma_dot : {0.1, 3.0, 50.0}) {
    const Real T = gv::simple_shear_temperature(gamma_dot, m);
    for (Real Phi : {0.2, 0.5, 0.6, 0.65}) {
      const Real G = gf::compress_G(Phi, 0.669), p_y = gf::p_yield(Phi, G, m);
      const Real eta = gf::viscosity(Phi, T, G, p_y, m, none);
      EXPECT_LT(rel_diff(1.5 * eta * gamma_dot * gamma_dot, gf::cooling_rate(Phi, T, G, p_y, m)), 1e-13);
      EXPECT_LT(rel_diff(eta * gamma_dot / gf::pressure(Phi, T, G, m), gv::simple_shear_stress_ratio(m)), 1e-13);
    }
  }
}

// The column's reference cell averages are exact, not sampled.
TEST(ExactSolutions, SegregationColumnCellAveragesAreExact) {
  const gf::verify::SegregationColumn col(1.0, 1.0, 0.4);  // shocks meet at t = 1, interface at 0.4
  // before the meeting: pure small below 0.2, mixed to 0.7, pure large above (t = 0.5)
  EXPECT_NEAR(col.cell_average(0.15, 0.25, 0.5), (0.05 * 1 + 0.05 * 0.4) / 0.1, 1e-15);
  EXPECT_NEAR(col.cell_average(0.65, 0.8, 0.5), (0.05 * 0.4) / 0.15, 1e-15);
  EXPECT_NEAR(col.cell_average(0.3, 0.4, 0.5), 0.4, 1e-15);
  // after: pure small below 0.4, pure large above; a cell cut at 1/5 of its height
  EXPECT_NEAR(col.cell_average(0.38, 0.48, 2.0), 0.2, 1e-14);
  EXPECT_EQ(col.cell_average(0.5, 0.6, 2.0), 0.0);
  EXPECT_EQ(col.cell_average(0.0, 0.1, 2.0), 1.0);
}
