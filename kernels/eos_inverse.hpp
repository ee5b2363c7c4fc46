#pragma once
// Inverse of the equation of state at fixed T and Phimax: the volume fraction whose pressure is p.
//   p = G (Phi T + T0 (Phi - Phi0)_+),  G = 1 / (1 - Phi/Pm)
// Multiplying by (1 - Phi/Pm) makes it linear in Phi on each branch, so the inverse is closed form:
//   Phi <= Phi0:  Phi = p / (T + p/Pm)
//   Phi >  Phi0:  Phi = (p + T0 Phi0) / (T + T0 + p/Pm)
// Both stay below Pm for every p >= 0. At T = 0 and p = 0 every Phi in [0, Phi0] has zero pressure
// (a dry, pressureless region): the caller's own value, capped at Phi0, is the answer.
#include "kernels/math.hpp"

namespace gf {

KOKKOS_INLINE_FUNCTION Real Phi_from_pressure(Real p, Real T, Real Pm, Real Phi0, Real T0, Real Phi_if_degenerate) {
  if (p <= 0) return T > 0 ? Real(0) : min2(max2(Phi_if_degenerate, Real(0)), Phi0);
  const Real below = p / (T + p / Pm);
  if (below <= Phi0) return below;
  return (p + T0 * Phi0) / (T + T0 + p / Pm);
}

}  // namespace gf

namespace gf {

// dPhi/dp of Phi_from_pressure at fixed T and Pm (the right derivative at a branch point): the
// diagonal of the all-speed pressure step's Newton matrix. Positive and non-increasing in p (each
// branch is concave, and the slope drops where the yield branch takes over), so Phi(p) is concave.
// At T = 0 and p = 0 it is the yield branch's slope at Phi0 (the pressureless range below Phi0 is the
// caller's to handle: any Phi up to Phi0 has p = 0 there).
KOKKOS_INLINE_FUNCTION Real dPhi_dpressure(Real p, Real T, Real Pm, Real Phi0, Real T0) {
  const Real pp = max2(p, Real(0));
  const Real dk = T + pp / Pm;
  if (T > 0 && pp <= Phi0 * dk) return T / (dk * dk);  // kinetic branch, Phi <= Phi0
  const Real dy = T + T0 + pp / Pm;
  return (T + T0 * (1 - Phi0 / Pm)) / (dy * dy);
}

}  // namespace gf
