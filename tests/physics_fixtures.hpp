#pragma once
// Material constants shared by the physics tests: the tumbler defaults of MODEL.md section 2.
#include <algorithm>
#include <cmath>

#include "kernels/closures.hpp"

namespace gf::test {

inline Material tumbler_material() {
  Material m{};
  m.Phi0 = 0.56;
  m.T0 = 0.1;
  m.eta0 = 8e-4;
  m.eps0 = 371;
  m.lambda0 = 2e-3;
  m.packing = PackingModel{};
  return m;
}

inline double rel_diff(double a, double b) {
  const double scale = std::max(std::fabs(a), std::fabs(b));
  return scale > 0 ? std::fabs(a - b) / scale : 0.0;
}

}  // namespace gf::test
