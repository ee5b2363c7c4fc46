#include "solvers/balancing.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace gf {

namespace {
using ComponentPolicy = Kokkos::MDRangePolicy<ExecSpace, Kokkos::Rank<4>, Kokkos::IndexType<int>>;
ComponentPolicy over_components(const Box& b, const Array4& v) {
  return ComponentPolicy({0, b.kl, b.jl, b.il}, {v.extent_int(0), b.ku, b.ju, b.iu});
}
}  // namespace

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

void BalancedMode::axpy_into(const Box& box, const Array4& x, const Real a, const Array4& y, const Array4& out) {
  Kokkos::parallel_for(
      "gf::balanced_project", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) {
        out(c, k, j, i) = x(c, k, j, i) + a * y(c, k, j, i);
      });
}

void BalancedMode::add_multiple(const Box& box, const Real a, const Array4& x, const Array4& y) {
  Kokkos::parallel_for(
      "gf::balanced_correct", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) { y(c, k, j, i) += a * x(c, k, j, i); });
}

}  // namespace gf
