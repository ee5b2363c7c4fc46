#pragma once
// Limited piecewise-linear (MUSCL) reconstruction. A limiter maps the two one-sided differences of
// a cell to its slope; face states are cell value +- slope/2. TVD limiters keep new extrema out.
#include "kernels/math.hpp"

namespace gf {

enum class Limiter : int { MinMod = 0, VanLeer = 1, MC = 2 };

KOKKOS_INLINE_FUNCTION Real limited_slope(Real dm, Real dp, Limiter lim) {
  if (dm * dp <= 0) return 0;
  switch (lim) {
    case Limiter::MinMod: return kmath::fabs(dm) < kmath::fabs(dp) ? dm : dp;
    case Limiter::VanLeer: return 2 * dm * dp / (dm + dp);
    case Limiter::MC:
    default: {
      const Real s = sign(dm);
      const Real a = min2(Real(2) * kmath::fabs(dm), Real(2) * kmath::fabs(dp));
      return s * min2(Real(0.5) * kmath::fabs(dm + dp), a);
    }
  }
}

// States either side of face i-1/2 from the four cells i-2, i-1, i, i+1 around it.
struct FaceStates {
  Real left, right;
};

KOKKOS_INLINE_FUNCTION FaceStates muscl_face(Real qmm, Real qm, Real qp, Real qpp, Limiter lim) {
  const Real sl = limited_slope(qm - qmm, qp - qm, lim);
  const Real sr = limited_slope(qp - qm, qpp - qp, lim);
  return {qm + Real(0.5) * sl, qp - Real(0.5) * sr};
}

}  // namespace gf
