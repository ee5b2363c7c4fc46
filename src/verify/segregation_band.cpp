#include "verify/segregation_band.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace gf::verify {

SegregationBand::SegregationBand(Real L_, Real w_, Real q_, Real s1_) : L(L_), w(w_), q(q_), s1(s1_) {
  if (!(L > 0) || !(w > 0 && w < L) || !(q > 0))
    throw InputError("exact solution: segregation band needs period L > 0, 0 < width < L, q > 0");
}

Real SegregationBand::valid_until() const { return std::min(w, L - w) / q; }

Real SegregationBand::c(Real s, Real t) const {
  if (t > valid_until() * (1 + 1e-12))
    throw InputError("exact solution: segregation band asked at t = " + std::to_string(t) +
                     " after its waves interact (t = " + std::to_string(valid_until()) + ")");
  // sigma in [0, L) above the lower edge; the shock sits at sigma = w, the fan straddles sigma = 0
  // (its lower half at sigma - L, just under the next band's lower edge).
  Real sigma = std::fmod(s - s1, L);
  if (sigma < 0) sigma += L;
  const Real spread = q * t;
  const Real below = sigma - L;  // in [-L, 0)
  if (sigma < spread) return 0.5 * (1 + sigma / spread);   // upper half of the fan (c >= 1/2)
  if (below >= -spread) return 0.5 * (1 + below / spread);  // lower half of the fan (c < 1/2)
  return sigma < w ? Real(1) : Real(0);
}

}  // namespace gf::verify
