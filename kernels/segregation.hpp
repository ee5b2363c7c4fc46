#pragma once
// Segregation flux at a face (MODEL.md sections 1 and 4) with Phi_f and T_f frozen:
//   h(phi) = U_n phi + q_n phi (Phi_f - phi) / Phi_f,   q_n = S0 sqrt(T_f) (g . n).
// J = S0 sqrt(T) g phi (Phi - phi)/Phi points along g, so small particles sink: on a face whose
// normal points up, g . n < 0 and q_n < 0.
//
// h'' = -2 q_n / Phi_f: concave for q_n > 0, convex for q_n < 0, linear for q_n = 0. The exact
// Godunov flux of a scalar law is min of h over [phiL, phiR] if phiL <= phiR, else max over
// [phiR, phiL], whatever the curvature. Only one kind of extremum can be interior:
//   q_n > 0 (concave): h(phi*) is a maximum -> matters only for the max branch (phiL > phiR);
//   q_n < 0 (convex):  h(phi*) is a minimum -> matters only for the min branch (phiL < phiR);
//   q_n = 0: min/max of the endpoints, i.e. plain upwinding of U_n phi.
// phi* = Phi_f (U_n + q_n) / (2 q_n) solves h'(phi*) = 0.
#include "kernels/math.hpp"

namespace gf {

KOKKOS_INLINE_FUNCTION Real segregation_q_n(Real S0, Real T_f, Real g_dot_n) { return S0 * safe_sqrt(T_f) * g_dot_n; }

// The shear-rate law (segregation.law = "shear_rate"): the small grains percolate along g at
// w = S gamma_dot (1 - c), S = 0.26 d_s ln(d_l / d_s) a length (DEM fits of Fan et al., JFM 741, 2014;
// Schlick et al., JFM 765, 2015), so J = S gamma_dot g_hat phi (Phi - phi) / Phi and
// q_n = S gamma_dot_f (g_hat . n), gamma_dot_f the face's shear rate (kernels/shear_rate.hpp).
KOKKOS_INLINE_FUNCTION Real shear_rate_q_n(Real S, Real gamma_f, Real g_hat_dot_n) { return S * gamma_f * g_hat_dot_n; }

// The small-particle share c = phi/Phi of a cell, 0 in vacuum (Phi <= Phi_vacuum). A true division,
// not phi * (1/Phi): x * (1/x) can round to 1 - 2^-53, and that c < 1 would leak a rounding-level
// segregation flux out of a pure small phase (phi = Phi must stay phi = Phi exactly).
KOKKOS_INLINE_FUNCTION Real small_fraction(Real phi, Real Phi, Real Phi_vacuum) {
  return Phi > Phi_vacuum ? clamp(phi / Phi, Real(0), Real(1)) : Real(0);
}

// Diffusive remixing (Gray & Chugunov, JFM 569, 2006): the phi flux -D Phi_f dc/dn, with the
// shear-rate law D = C_D dbar^2 gamma_dot of the DEM fits by Fan et al. (JFM 741, 2014) and Schlick
// et al. (JFM 765, 2015). The model's shear rate at its steady shear balance (MODEL.md 5.4,
// T = 3 eta0 gamma_dot^2 / (2 eps0)) is gamma_dot = sqrt(T) / l, l = sqrt(3 eta0 / (2 eps0)), so
// D = L_D sqrt(T) with the remixing length L_D = C_D dbar^2 / l. Like the segregation speed q it
// scales with sqrt(T): their ratio, the Peclet number, does not depend on how agitated the flow is.
KOKKOS_INLINE_FUNCTION Real remixing_diffusivity(Real L_D, Real T_f) { return L_D * safe_sqrt(T_f); }

// Under the shear-rate law the remixing takes the measured shear rate directly: D = A_D gamma_dot_f,
// A_D = C_D dbar^2. With q_n from the same gamma_dot_f their ratio, the Peclet number, is again
// independent of how fast the flow shears.
KOKKOS_INLINE_FUNCTION Real shear_rate_remixing_diffusivity(Real A_D, Real gamma_f) { return A_D * gamma_f; }

// The remixing flux of phi through a face from the two cells' shares cL, cR at distance h (Phi_f =
// the smaller of the two cells' Phi: with D dt (1/dx^2 + 1/dy^2) <= 1/2 the update is then a convex
// combination of c values, so it keeps 0 <= phi <= Phi).
KOKKOS_INLINE_FUNCTION Real remixing_face_flux(Real cL, Real cR, Real Phi_f, Real D, Real h) {
  return -D * Phi_f * (cR - cL) / h;
}

// h(phi) for phi in [0, Phi_f].
KOKKOS_INLINE_FUNCTION Real segregation_phi_flux(Real phi, Real Phi_f, Real U_n, Real q_n) {
  return phi * (U_n + q_n * (1 - phi / Phi_f));
}

// Largest |h'| over [0, Phi_f]: h' runs linearly from U_n + q_n to U_n - q_n. For the CFL condition
// dt max|h'| <= dx under which the Godunov update keeps 0 <= phi <= Phi (frozen uniform Phi).
KOKKOS_INLINE_FUNCTION Real segregation_max_speed(Real U_n, Real q_n) { return kmath::fabs(U_n) + kmath::fabs(q_n); }

// Exact Godunov flux of h between the face states phiL, phiR. States are clamped to [0, Phi_f] (the
// quadratic outside it would segregate backwards); a vacuum face (Phi_f <= 0) carries no flux.
KOKKOS_INLINE_FUNCTION Real godunov_segregation_flux(Real phiL, Real phiR, Real Phi_f, Real U_n, Real q_n) {
  if (!(Phi_f > 0)) return Real(0);
  const Real pL = clamp(phiL, Real(0), Phi_f), pR = clamp(phiR, Real(0), Phi_f);
  const Real hL = segregation_phi_flux(pL, Phi_f, U_n, q_n), hR = segregation_phi_flux(pR, Phi_f, U_n, q_n);
  const bool minimise = pL <= pR;
  Real flux = minimise ? min2(hL, hR) : max2(hL, hR);
  const bool interior_extremum_counts = (q_n > 0 && !minimise) || (q_n < 0 && minimise);
  if (interior_extremum_counts) {
    const Real phi_star = Phi_f * (U_n + q_n) / (2 * q_n);
    if (phi_star > min2(pL, pR) && phi_star < max2(pL, pR)) {
      const Real h_star = segregation_phi_flux(phi_star, Phi_f, U_n, q_n);
      flux = minimise ? min2(flux, h_star) : max2(flux, h_star);
    }
  }
  return flux;
}

// The form the flow stepper needs: the advective part rides on the mass flux F of the Phi equation
// (phi flux = F c_upwind, so c = 0 and c = 1 stay exact and 0 <= c <= 1 follows from the Phi update),
// plus the pure segregation Godunov flux of q_n Phi_f c (1 - c) from the face shares cL, cR. Passing
// phi = Phi_f c (not the raw one-sided phi) makes a pure phase carry no segregation flux even where
// Phi jumps across the face.
KOKKOS_INLINE_FUNCTION Real segregation_face_flux(Real F_mass, Real cL, Real cR, Real Phi_f, Real q_n) {
  const Real advective = F_mass * (F_mass >= 0 ? cL : cR);
  return advective + godunov_segregation_flux(Phi_f * cL, Phi_f * cR, Phi_f, Real(0), q_n);
}

}  // namespace gf
