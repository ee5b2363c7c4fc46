#pragma once
// Point pieces of the all-speed pressure step (src/physics/flow/flow_allspeed.hpp): what crosses one
// face between a left cell L and a right cell R along direction d (normal from L to R, spacing h).
// Momentum is Phi u per unit material density, so its pressure gradient has the constant coefficient 1.
#include "kernels/math.hpp"

namespace gf {

// The volume fraction gravity moves across a face: the two cells' mean (the explicit scheme's
// discrete lithostatic balance p_R - p_L = g_d h (Phi_L + Phi_R) / 2 is then the implicit step's
// rest state too), at most twice the cell gravity takes it from (R for g_d < 0). The cap keeps the
// explicit part of the mass flux from draining a thin layer over a dense one faster than
// 2 |g_d| dt^2 / h of its content, and moves nothing out of a vacuum cell (Phi <= Phi_vacuum: no
// material in the model's sense, and below the free-fall limit of the step's size).
KOKKOS_INLINE_FUNCTION Real gravity_face_Phi(Real Phi_L, Real Phi_R, Real g_d, Real Phi_vacuum) {
  const Real upstream = g_d < 0 ? Phi_R : Phi_L;
  return upstream > Phi_vacuum ? min2(Real(0.5) * (Phi_L + Phi_R), 2 * upstream) : Real(0);
}

// Normal acceleration of the momentum at the face: gravity on the face's material less the
// pressure gradient. Zero exactly in the discrete rest state.
KOKKOS_INLINE_FUNCTION Real face_acceleration(Real Phi_L, Real Phi_R, Real p_L, Real p_R, Real g_d, Real h,
                                              Real Phi_vacuum) {
  return gravity_face_Phi(Phi_L, Phi_R, g_d, Phi_vacuum) * g_d - (p_R - p_L) / h;
}

// The share of a face's impulse dt a_f (per unit face volume) that goes to the momentum density of
// one of its two cells (volume fractions kappa, 1 for full cells): in proportion to their mass, so
// the impulse is conserved and a nearly empty cell next to a dense one (a free surface) takes the
// face's velocity change, not half the dense side's momentum (which gave the first dust above a
// resting bed speeds of metres per second). Two empty cells share by volume.
KOKKOS_INLINE_FUNCTION Real impulse_share(Real Phi_cell, Real kappa_cell, Real Phi_other, Real kappa_other) {
  const Real mass = kappa_cell * Phi_cell + kappa_other * Phi_other;
  if (mass > 0) return Phi_cell / mass;
  const Real vol = kappa_cell + kappa_other;
  return vol > 0 ? 1 / vol : Real(0);
}

// Mass flux by the face-mean normal velocity u_f, the upwind cell's Phi: bounded (a cell loses at
// most Phi dt |u_f| / h through the face), and zero when u_f is.
KOKKOS_INLINE_FUNCTION Real upwind_mass_flux(Real Phi_L, Real Phi_R, Real u_f) {
  return u_f * (u_f >= 0 ? Phi_L : Phi_R);
}

}  // namespace gf
