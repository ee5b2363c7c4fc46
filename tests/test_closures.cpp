#include <gtest/gtest.h>

#include <cmath>

#include "kernels/closures.hpp"
#include "physics_fixtures.hpp"

using gf::Real;
using gf::test::rel_diff;

// MODEL.md section 1 tabulates Phimax(c) to three decimals. Its 0.669 at c = 0.5 is a rounding slip:
// by hand 0.632 + 0.048 (5/3) (5/7)^(7/3) = 0.66849, so the table entry used here is 0.6685.
TEST(Closures, PhimaxMatchesModelTable) {
  const gf::PackingModel pk{};
  const Real c[] = {0.0, 0.1, 0.3, 0.5, 0.7, 1.0};
  const Real expected[] = {0.632, 0.661, 0.680, 0.6685, 0.648, 0.632};
  for (int n = 0; n < 6; ++n) EXPECT_NEAR(gf::phimax(c[n], pk), expected[n], 5e-4) << "c = " << c[n];
  EXPECT_NEAR(gf::phimax(pk.cs, pk), pk.Pm + pk.dP, 1e-15);
  // The peak is at c = cs: both neighbours are lower.
  EXPECT_LT(gf::phimax(pk.cs - 1e-4, pk), gf::phimax(pk.cs, pk));
  EXPECT_LT(gf::phimax(pk.cs + 1e-4, pk), gf::phimax(pk.cs, pk));
  // Out-of-range shares are clamped, not NaN.
  EXPECT_EQ(gf::phimax(-0.2, pk), pk.Pm);
  EXPECT_EQ(gf::phimax(1.3, pk), pk.Pm);
  gf::PackingModel mono{};
  mono.constant = true;
  mono.value = 0.6;
  EXPECT_EQ(gf::phimax(0.3, mono), 0.6);
}

TEST(Closures, CompressibilityFactorAndItsCap) {
  EXPECT_EQ(gf::compress_G(0.0, 0.64), 1.0);
  EXPECT_NEAR(gf::compress_G(0.32, 0.64), 2.0, 1e-15);
  // At and beyond Phimax: large but finite.
  for (Real Phi : {0.64, 0.64 * (1 + 1e-14), 0.7, 1.0}) {
    const Real G = gf::compress_G(Phi, 0.64);
    EXPECT_TRUE(std::isfinite(G));
    EXPECT_EQ(G, 1 / gf::kMinPackingGap);
  }
  // Just below the cap G still follows the formula.
  EXPECT_NEAR(gf::compress_G(0.64 * (1 - 1e-6), 0.64), 1e6, 1e-3);
}

TEST(Closures, YieldPressureIsZeroAtAndBelowPhi0) {
  const gf::Material m = gf::test::tumbler_material();
  EXPECT_EQ(gf::p_yield(0.3, 2.0, m), 0.0);
  EXPECT_EQ(gf::p_yield(m.Phi0, 2.0, m), 0.0);
  EXPECT_NEAR(gf::p_yield(0.6, 20.0, m), m.T0 * 0.04 * 20.0, 1e-15);
  EXPECT_NEAR(gf::pressure(0.6, 0.01, 20.0, m), 0.6 * 0.01 * 20.0 + m.T0 * 0.04 * 20.0, 1e-15);
}

// The product forms equal the paper's (1 + r) forms, r = p_y / p_k, wherever r is finite.
TEST(Closures, TransportCoefficientsEqualPaperForms) {
  const gf::Material m = gf::test::tumbler_material();
  const gf::Regularisation reg{1e-10};
  const Real Phimax = gf::phimax(0.5, m.packing);
  for (Real Phi : {0.2, 0.58, 0.64}) {
    for (Real T : {1e-6, 1e-3, 0.5}) {
      const Real G = gf::compress_G(Phi, Phimax);
      const Real p_y = gf::p_yield(Phi, G, m), p_k = gf::p_kinetic(Phi, T, G);
      const Real r = p_y / p_k;
      EXPECT_LT(rel_diff(gf::viscosity(Phi, T, G, p_y, m, reg), m.eta0 * std::sqrt(T) * Phi * G * (1 + r)), 1e-14);
      EXPECT_LT(rel_diff(gf::dissipation(Phi, T, G, p_y, m, reg), m.eps0 * std::sqrt(T) * G * (1 + r)), 1e-14);
      EXPECT_LT(rel_diff(gf::conductivity(Phi, T, G, p_y, m, reg), m.lambda0 * std::sqrt(T) * Phi * G * (1 + r)),
                1e-14);
      EXPECT_LT(rel_diff(gf::cooling_rate(Phi, T, G, p_y, m),
                         gf::dissipation(Phi, T, G, p_y, m, reg) * Phi * T), 1e-14);
    }
  }
}

// At T = 0 the yield parts are capped by the floor; without yield they vanish.
TEST(Closures, FloorCapsYieldPartsAtZeroTemperature) {
  const gf::Material m = gf::test::tumbler_material();
  const gf::Regularisation reg{1e-8};
  const Real G = gf::compress_G(0.6, 0.632), p_y = gf::p_yield(0.6, G, m);
  EXPECT_NEAR(gf::viscosity(0.6, 0.0, G, p_y, m, reg), m.eta0 * p_y / 1e-4, 1e-12);
  EXPECT_NEAR(gf::dissipation(0.6, 0.0, G, p_y, m, reg), m.eps0 * p_y / (0.6 * 1e-4), 1e-9);
  EXPECT_NEAR(gf::conductivity(0.6, 0.0, G, p_y, m, reg), m.lambda0 * p_y / 1e-4, 1e-12);
  EXPECT_EQ(gf::viscosity(0.3, 0.0, 2.0, 0.0, m, reg), 0.0);
  EXPECT_EQ(gf::cooling_rate(0.6, 0.0, G, p_y, m), 0.0);
  // The floor acts on the yield part only: above T_floor it changes nothing.
  EXPECT_EQ(gf::viscosity(0.6, 1e-3, G, p_y, m, reg), gf::viscosity(0.6, 1e-3, G, p_y, m, gf::Regularisation{0}));
}

// c_s^2 = dp/dPhi at fixed T and c, checked by central differences of the pressure.
TEST(Closures, SoundSpeedIsPressureDerivative) {
  const gf::Material m = gf::test::tumbler_material();
  for (Real c : {0.0, 0.3, 0.5}) {
    const Real Phimax = gf::phimax(c, m.packing);
    for (Real Phi : {0.1, 0.45, 0.58, 0.62, 0.63}) {
      for (Real T : {0.0, 1e-4, 0.2}) {
        const Real h = 1e-7;
        auto p = [&](Real P) { return gf::pressure(P, T, gf::compress_G(P, Phimax), m); };
        const Real fd = (p(Phi + h) - p(Phi - h)) / (2 * h);
        if (fd == 0) {
          EXPECT_EQ(gf::sound_speed2(Phi, T, c, m), 0.0);
          continue;
        }
        EXPECT_LT(rel_diff(gf::sound_speed2(Phi, T, c, m), fd), 1e-6) << "c " << c << " Phi " << Phi << " T " << T;
      }
    }
  }
}

TEST(Closures, LithostaticPhiInvertsYieldPressure) {
  const gf::Material m = gf::test::tumbler_material();
  for (Real Phimax : {0.632, 0.68}) {
    EXPECT_EQ(gf::lithostatic_Phi(0.0, Phimax, m), m.Phi0);
    for (Real p : {1e-8, 1e-3, 0.45, 10.0, 1e4}) {
      const Real Phi = gf::lithostatic_Phi(p, Phimax, m);
      EXPECT_GT(Phi, m.Phi0);
      EXPECT_LT(Phi, Phimax);
      // Round-off is amplified by the cancellations in Phi - Phi0 and 1 - Phi/Phimax.
      const Real condition = Phi / (Phi - m.Phi0) + 1 / (1 - Phi / Phimax);
      EXPECT_LT(rel_diff(gf::p_yield(Phi, gf::compress_G(Phi, Phimax), m), p), 4e-16 * condition) << p;
    }
  }
}

// Hydrostatic balance dp/d(depth) = Phi |g|, checked by differentiating depth(p).
TEST(Closures, LithostaticDepthSatisfiesHydrostaticBalance) {
  const gf::Material m = gf::test::tumbler_material();
  const Real g = 9.81, Phimax = 0.669;
  EXPECT_EQ(gf::lithostatic_depth(0.0, Phimax, m, g), 0.0);
  for (Real p : {1e-4, 0.05, 0.45, 3.0}) {
    const Real h = 1e-6 * p;
    const Real dz_dp = (gf::lithostatic_depth(p + h, Phimax, m, g) - gf::lithostatic_depth(p - h, Phimax, m, g)) / (2 * h);
    EXPECT_LT(rel_diff(dz_dp, 1 / (gf::lithostatic_Phi(p, Phimax, m) * g)), 1e-8) << p;
  }
}

TEST(Closures, LithostaticPressureAtDepthInvertsDepth) {
  const gf::Material m = gf::test::tumbler_material();
  const Real g = 9.81;
  for (Real Phimax : {0.632, 0.669, 0.68}) {
    EXPECT_EQ(gf::lithostatic_p_at_depth(0.0, Phimax, m, g), 0.0);
    for (Real depth : {1e-9, 1e-5, 1e-2, 0.075, 1.0, 100.0}) {
      const Real p = gf::lithostatic_p_at_depth(depth, Phimax, m, g);
      EXPECT_LT(rel_diff(gf::lithostatic_depth(p, Phimax, m, g), depth), 1e-13) << depth;
    }
  }
}

// MODEL.md section 2: the bed bottom (0.075 m) of a monodisperse bed: p = 0.45, Phi = 0.623.
TEST(Closures, LithostaticBedBottomMatchesModelNumbers) {
  const gf::Material m = gf::test::tumbler_material();
  const Real p = gf::lithostatic_p_at_depth(0.075, 0.632, m, 9.81);
  EXPECT_NEAR(p, 0.45, 0.005);
  EXPECT_NEAR(gf::lithostatic_Phi(p, 0.632, m), 0.623, 5e-4);
}
