#include "solvers/rate_extrapolation.hpp"

#include <utility>

namespace gf {

RateExtrapolation::RateExtrapolation(const std::string& name, const int ncomp, const int nk, const int nj,
                                     const int ni)
    : last_(name + "_rate_last", ncomp, nk, nj, ni), before_(name + "_rate_before", ncomp, nk, nj, ni) {}

void RateExtrapolation::add_guess(const Box& box, const Array4& x, const Real dt) const {
  if (known_ == 0) return;
  const Array4 r1 = last_, r0 = before_;
  const bool linear = known_ == 2;  // with one rate, r_before may hold a discarded step's numbers
  const int nc = x.extent_int(0);
  par_for("rate_extrapolation_guess", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    for (int c = 0; c < nc; ++c)
      x(c, k, j, i) += linear ? dt * (2 * r1(c, k, j, i) - r0(c, k, j, i)) : dt * r1(c, k, j, i);
  });
}

void RateExtrapolation::commit() {
  std::swap(last_, before_);
  if (known_ < 2) ++known_;
}

}  // namespace gf
