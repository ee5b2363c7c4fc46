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
