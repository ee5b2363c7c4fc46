#pragma once
// Point closures of the hybrid kinetic / yield model (MODEL.md section 1, paper eqs. 11-17) and the
// lithostatic state at rest (MODEL.md section 2). Pressures are per unit material density (m^2/s^2).
//
// Yield parts are evaluated as products, never through r = p_y / p_k, because p_k -> 0 as T -> 0:
//   eta    = eta0    (sqrt(T) Phi G + p_y / sqrt(T))
//   eps    = eps0    (sqrt(T) G     + p_y / (Phi sqrt(T)))
//   lambda = lambda0 (sqrt(T) Phi G + p_y / sqrt(T))
#include "kernels/math.hpp"

namespace gf {

// Maximum packing of the binary mixture as a function of the small-particle share c = phi / Phi.
struct PackingModel {
  bool constant = false;  // true: Phimax = value for every c (monodisperse scenes)
  Real Pm = 0.632;        // packing of either pure phase
  Real dP = 0.048;        // excess packing at the peak
  Real cs = 0.3;          // share of small particles at the peak
  Real value = 0.632;     // Phimax when constant
};

struct Material {
  Real Phi0;     // packing above which the yield pressure acts
  Real T0;       // yield pressure scale (m^2/s^2)
  Real eta0;     // viscosity coefficient (m)
  Real eps0;     // dissipation coefficient (1/m)
  Real lambda0;  // conductivity coefficient (m)
  PackingModel packing;
};

// Floor on T inside the 1/sqrt(T) of the yield parts only: it caps eta at eta0 p_y / sqrt(T_floor).
// T_floor must be > 0 where p_y > 0 and T can reach 0; the kinetic parts always use the true T.
struct Regularisation {
  Real T_floor;
};

// Phimax(c) = Pm + dP (c/cs) ((1-c)/(1-cs))^((1-cs)/cs): Pm at c = 0 and 1, peak Pm + dP at c = cs.
KOKKOS_INLINE_FUNCTION Real phimax(Real c, PackingModel pk) {
  if (pk.constant) return pk.value;
  const Real cc = clamp(c, Real(0), Real(1));  // pow of a negative base would be NaN
  return pk.Pm + pk.dP * (cc / pk.cs) * kmath::pow((1 - cc) / (1 - pk.cs), (1 - pk.cs) / pk.cs);
}

// Smallest admissible gap 1 - Phi/Phimax: G never exceeds 1/kMinPackingGap.
constexpr Real kMinPackingGap = 1e-12;

// G = 1 / (1 - Phi/Phimax). The caller keeps Phi < Phimax; at or beyond it G is capped at
// 1/kMinPackingGap (1e12), a large finite value, so a bad state shows up as a huge pressure and sound
// speed (and a tiny time step) instead of inf/NaN propagating through the fluxes.
KOKKOS_INLINE_FUNCTION Real compress_G(Real Phi, Real Phimax) {
  return 1 / max2(1 - Phi / Phimax, kMinPackingGap);
}

KOKKOS_INLINE_FUNCTION Real p_kinetic(Real Phi, Real T, Real G) { return Phi * max2(T, Real(0)) * G; }

// Heaviside(Phi - Phi0) T0 (Phi - Phi0) G: zero at and below Phi0.
KOKKOS_INLINE_FUNCTION Real p_yield(Real Phi, Real G, Material m) {
  return Phi > m.Phi0 ? m.T0 * (Phi - m.Phi0) * G : Real(0);
}

KOKKOS_INLINE_FUNCTION Real pressure(Real Phi, Real T, Real G, Material m) {
  return p_kinetic(Phi, T, G) + p_yield(Phi, G, m);
}

// sqrt(max(T, T_floor)) for the yield parts.
KOKKOS_INLINE_FUNCTION Real sqrt_T_floored(Real T, Regularisation reg) { return kmath::sqrt(max2(T, reg.T_floor)); }

KOKKOS_INLINE_FUNCTION Real viscosity(Real Phi, Real T, Real G, Real p_y, Material m, Regularisation reg) {
  const Real yield = p_y > 0 ? p_y / sqrt_T_floored(T, reg) : Real(0);
  return m.eta0 * (safe_sqrt(T) * Phi * G + yield);
}

// p_y > 0 implies Phi > Phi0 >= 0, so the division by Phi is safe whenever it is reached.
KOKKOS_INLINE_FUNCTION Real dissipation(Real Phi, Real T, Real G, Real p_y, Material m, Regularisation reg) {
  const Real yield = p_y > 0 ? p_y / (Phi * sqrt_T_floored(T, reg)) : Real(0);
  return m.eps0 * (safe_sqrt(T) * G + yield);
}

KOKKOS_INLINE_FUNCTION Real conductivity(Real Phi, Real T, Real G, Real p_y, Material m, Regularisation reg) {
  const Real yield = p_y > 0 ? p_y / sqrt_T_floored(T, reg) : Real(0);
  return m.lambda0 * (safe_sqrt(T) * Phi * G + yield);
}

// The sink of the T equation, eps Phi T = eps0 sqrt(T) (G Phi T + p_y): regular at T = 0, no floor needed.
KOKKOS_INLINE_FUNCTION Real cooling_rate(Real Phi, Real T, Real G, Real p_y, Material m) {
  return m.eps0 * safe_sqrt(T) * (G * Phi * max2(T, Real(0)) + p_y);
}

// c_s^2 = dp/dPhi at fixed T and c (the T equation has no p div(u) work, so T is only advected).
// With G = Pm/(Pm - Phi), dG/dPhi = G^2/Pm, hence
//   d(Phi G)/dPhi          = G + Phi G^2/Pm                    = G^2
//   d((Phi - Phi0) G)/dPhi = G + (Phi - Phi0) G^2/Pm           = G^2 (1 - Phi0/Pm)
// so c_s^2 = G^2 (T + H(Phi - Phi0) T0 (1 - Phi0/Pm)) with Pm = Phimax(c).
KOKKOS_INLINE_FUNCTION Real sound_speed2(Real Phi, Real T, Real c, Material m) {
  const Real Pm = phimax(c, m.packing);
  const Real G = compress_G(Phi, Pm);
  const Real yield = Phi > m.Phi0 ? m.T0 * (1 - m.Phi0 / Pm) : Real(0);
  return G * G * (max2(T, Real(0)) + yield);
}

// ---- Lithostatic state at rest (T = 0, uniform c so Phimax is one number) ----

// Packing carrying pressure p at rest: the inverse of p = p_yield(Phi) = T0 (Phi - Phi0) G, i.e.
// Phi = (p + T0 Phi0) / (T0 + p/Phimax). This is also "Phi from yield pressure": there is no separate
// function. For p <= 0 it returns Phi0, the densest state without yield pressure.
KOKKOS_INLINE_FUNCTION Real lithostatic_Phi(Real p, Real Phimax, Material m) {
  const Real pp = max2(p, Real(0));
  return (pp + m.T0 * m.Phi0) / (m.T0 + pp / Phimax);
}

// Depth below the free surface where the rest pressure is p: integral of dp / (Phi(p) |g|) from 0,
//   depth = (p/Phimax + T0 (1 - Phi0/Phimax) ln(1 + p/(T0 Phi0))) / |g|.
KOKKOS_INLINE_FUNCTION Real lithostatic_depth(Real p, Real Phimax, Material m, Real g_abs) {
  const Real pp = max2(p, Real(0));
  return (pp / Phimax + m.T0 * (1 - m.Phi0 / Phimax) * kmath::log1p(pp / (m.T0 * m.Phi0))) / g_abs;
}

// Inverse of lithostatic_depth. depth(p) is increasing and concave (d depth/dp = 1/(Phi |g|), Phi
// increasing in p), so Newton from p = 0 stays left of the root and increases monotonically; the
// bracket [0, Phimax |g| depth] (from depth >= p/(Phimax |g|)) guards rounding. Fixed iteration cap.
KOKKOS_INLINE_FUNCTION Real lithostatic_p_at_depth(Real depth, Real Phimax, Material m, Real g_abs) {
  if (!(depth > 0)) return Real(0);
  const Real p_hi = Phimax * g_abs * depth;
  Real p = 0;
  for (int it = 0; it < 100; ++it) {
    const Real f = lithostatic_depth(p, Phimax, m, g_abs) - depth;
    const Real dfdp = 1 / (lithostatic_Phi(p, Phimax, m) * g_abs);
    const Real next = clamp(p - f / dfdp, Real(0), p_hi);
    const bool done = kmath::fabs(next - p) <= Real(1e-15) * next;
    p = next;
    if (done) break;
  }
  return p;
}

}  // namespace gf
