#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kernels/segregation.hpp"
#include "verify/exact_solutions.hpp"

using gf::Real;

namespace {

Real h(Real phi, Real Phi_f, Real U, Real q) { return gf::segregation_phi_flux(phi, Phi_f, U, q); }

}  // namespace

// Godunov = min over [phiL, phiR] (phiL <= phiR) or max over [phiR, phiL], by brute-force sampling.
// Sampling misses an interior extremum by at most |q|/Phi_f (spacing/2)^2 (h is quadratic).
TEST(SegregationFlux, GodunovEqualsBruteForceExtremum) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<Real> unit(0, 1), sym(-1, 1);
  const int samples = 2000;
  int interior_hits = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Real Phi_f = 0.05 + 0.6 * unit(rng);
    const Real q = (trial % 5 == 0 ? 0.0 : sym(rng)), U = (trial % 7 == 0 ? 0.0 : 0.7 * sym(rng));
    const Real phiL = Phi_f * unit(rng), phiR = Phi_f * unit(rng);
    const Real lo = std::min(phiL, phiR), hi = std::max(phiL, phiR);
    const bool minimise = phiL <= phiR;
    Real extreme = h(phiL, Phi_f, U, q);
    for (int k = 0; k <= samples; ++k) {
      const Real v = h(lo + (hi - lo) * k / samples, Phi_f, U, q);
      extreme = minimise ? std::min(extreme, v) : std::max(extreme, v);
    }
    const Real F = gf::godunov_segregation_flux(phiL, phiR, Phi_f, U, q);
    const Real miss = std::fabs(q) / Phi_f * std::pow(0.5 * (hi - lo) / samples, 2) + 1e-15;
    if (std::fabs(F - h(phiL, Phi_f, U, q)) > 1e-12 && std::fabs(F - h(phiR, Phi_f, U, q)) > 1e-12) ++interior_hits;
    if (minimise) {
      EXPECT_LE(F, extreme + 1e-15);
      EXPECT_GE(F, extreme - miss);
    } else {
      EXPECT_GE(F, extreme - 1e-15);
      EXPECT_LE(F, extreme + miss);
    }
  }
  // Both kinds of interior extremum (concave max, convex min) occurred.
  EXPECT_GT(interior_hits, 100);
}

TEST(SegregationFlux, ConsistentWithPhysicalFlux) {
  for (Real q : {-0.8, 0.0, 0.5}) {
    for (Real U : {-0.3, 0.0, 0.4}) {
      for (Real phi : {0.0, 0.1, 0.3, 0.6}) {
        EXPECT_EQ(gf::godunov_segregation_flux(phi, phi, 0.6, U, q), h(phi, 0.6, U, q));
      }
    }
  }
}

// Monotone flux: non-decreasing in phiL, non-increasing in phiR.
TEST(SegregationFlux, MonotoneInBothStates) {
  const Real Phi_f = 0.6;
  const int n = 60;
  for (Real q : {-0.8, -0.2, 0.3, 0.9}) {
    for (Real U : {-0.5, 0.0, 0.25}) {
      for (int j = 0; j <= n; ++j) {
        const Real fixed = Phi_f * j / n;
        for (int i = 1; i <= n; ++i) {
          const Real a = Phi_f * (i - 1) / n, b = Phi_f * i / n;
          EXPECT_LE(gf::godunov_segregation_flux(a, fixed, Phi_f, U, q),
                    gf::godunov_segregation_flux(b, fixed, Phi_f, U, q) + 1e-16);
          EXPECT_GE(gf::godunov_segregation_flux(fixed, a, Phi_f, U, q) + 1e-16,
                    gf::godunov_segregation_flux(fixed, b, Phi_f, U, q));
        }
      }
    }
  }
}

TEST(SegregationFlux, UpwindsWithoutSegregationAndVanishesForPurePhases) {
  EXPECT_EQ(gf::godunov_segregation_flux(0.2, 0.5, 0.6, 0.3, 0.0), 0.3 * 0.2);
  EXPECT_EQ(gf::godunov_segregation_flux(0.2, 0.5, 0.6, -0.3, 0.0), -0.3 * 0.5);
  // Pure large (phi = 0) and pure small (phi = Phi_f) carry no segregation flux.
  EXPECT_EQ(gf::godunov_segregation_flux(0.0, 0.0, 0.6, 0.0, 0.7), 0.0);
  EXPECT_EQ(gf::godunov_segregation_flux(0.6, 0.6, 0.6, 0.0, -0.7), 0.0);
  // Vacuum face.
  EXPECT_EQ(gf::godunov_segregation_flux(0.0, 0.0, 0.0, 0.3, 0.7), 0.0);
  // Mass-flux form: pure phases ride exactly on the mass flux, even with F = 0 there is no segregation.
  EXPECT_EQ(gf::segregation_face_flux(0.37, 1.0, 1.0, 0.6, -0.9), 0.37);
  EXPECT_EQ(gf::segregation_face_flux(-0.37, 0.0, 0.0, 0.6, -0.9), 0.0);
  EXPECT_EQ(gf::segregation_face_flux(0.0, 0.4, 0.7, 0.6, -0.9),
            gf::godunov_segregation_flux(0.24, 0.42, 0.6, 0.0, -0.9));
  // A face whose normal points up carries small particles down.
  EXPECT_LT(gf::godunov_segregation_flux(0.3, 0.3, 0.6, 0.0, gf::segregation_q_n(1.5, 0.01, -9.81)), 0.0);
}

namespace {

struct ColumnRun {
  Real l1_error, max_bound_violation, mass_drift;
};

// Godunov finite volumes for the frozen segregation column (MODEL 5.5): n cells on [0, H], Phi
// uniform, no flux through the end faces, forward Euler at CFL 0.9.
ColumnRun run_column(int n, Real t_end) {
  const Real H = 0.1, Phi = 0.6, c0 = 0.3731, q = 0.05;  // c0 H on no cell face
  const Real dz = H / n, dt_max = 0.9 * dz / gf::segregation_max_speed(0, q);
  std::vector<Real> phi(n, c0 * Phi), flux(n + 1, 0.0);
  const Real mass0 = c0 * Phi * H;
  Real t = 0, violation = 0;
  while (t < t_end) {
    const Real dt = std::min(dt_max, t_end - t);
    for (int f = 1; f < n; ++f) flux[f] = gf::godunov_segregation_flux(phi[f - 1], phi[f], Phi, 0.0, -q);
    for (int i = 0; i < n; ++i) {
      phi[i] -= dt / dz * (flux[i + 1] - flux[i]);
      violation = std::max({violation, -phi[i], phi[i] - Phi});
    }
    t += dt;
  }
  const gf::verify::SegregationColumn exact(H, q, c0);
  Real l1 = 0, mass = 0;
  for (int i = 0; i < n; ++i) {
    // Exact cell average of the piecewise-constant solution: overlap lengths with its three parts.
    const Real z0 = i * dz, z1 = z0 + dz;
    auto overlap = [&](Real a, Real b) { return std::max(0.0, std::min(z1, b) - std::max(z0, a)); };
    const Real zl = exact.lower_shock(t_end), zu = exact.upper_shock(t_end);
    const Real avg = (overlap(0, zl) + c0 * overlap(zl, zu)) / dz;
    l1 += std::fabs(phi[i] / Phi - avg) * dz;
    mass += phi[i] * dz;
  }
  return {l1 / H, violation, std::fabs(mass - mass0) / mass0};
}

}  // namespace

// The Godunov update keeps 0 <= phi <= Phi and conserves phi. Before the shocks meet (t = H/q = 2)
// it converges at first order in L1 (measured 2.3e-3, 1.0e-3, 5.8e-4, 2.2e-4 for n = 50..400; single
// halvings vary from 0.8 to 1.4 with the shock positions on the grid, so the order is taken over the
// whole range). After they meet it holds the steady 1|0 interface exactly: a stationary shock.
TEST(SegregationFlux, ColumnStaysBoundedConservesAndConverges) {
  const int sizes[] = {50, 100, 200, 400};
  Real first = 0, last = 0;
  for (int n : sizes) {
    const ColumnRun run = run_column(n, 1.0);
    EXPECT_LE(run.max_bound_violation, 1e-15) << n;
    EXPECT_LT(run.mass_drift, 1e-13) << n;
    EXPECT_LT(run.l1_error, 0.15 / n) << n;
    EXPECT_GT(run.l1_error, 0.02 / n) << "smeared shocks cannot be this accurate: n " << n;
    if (n == sizes[0]) first = run.l1_error;
    last = run.l1_error;
  }
  EXPECT_GT(std::log2(first / last) / 3, 0.9);
  for (Real t_end : {3.0, 6.0}) {
    for (int n : sizes) {
      const ColumnRun run = run_column(n, t_end);
      EXPECT_LE(run.max_bound_violation, 1e-15) << n;
      EXPECT_LT(run.mass_drift, 1e-13) << n;
      EXPECT_LT(run.l1_error, 1e-14) << "n " << n << " t " << t_end;
    }
  }
}
