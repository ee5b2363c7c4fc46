#include "solvers/balancing.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace gf {

void BalancedMode::set(const Box& box, const Array4& z, const Array4& az) {
  const Real e = dot(box, z, az);
  if (!(e > 0) || !std::isfinite(e))
    throw NumericalError("balanced mode: z.Az = " + std::to_string(e) + " is not positive (operator not SPD on it)");
  z_ = z;
  az_ = az;
  e_ = e;
  active_ = true;
}

void BalancedMode::reserve_like(const Array4& r) const {
  const bool sized = s_.extent(0) == r.extent(0) && s_.extent(1) == r.extent(1) && s_.extent(2) == r.extent(2) &&
                     s_.extent(3) == r.extent(3);
  if (!sized) s_ = Array4("gf::balanced_s", r.extent(0), r.extent(1), r.extent(2), r.extent(3));
}

}  // namespace gf
