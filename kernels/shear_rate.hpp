#pragma once
// The objective shear rate of a plane flow, for the shear-rate segregation law (kernels/segregation.hpp):
//   gamma_dot = sqrt(2 D':D'),  D' = D - tr(D)/2 I the in-plane deviator of D = (grad u + grad u^T)/2,
//             = sqrt((du_x/dx - du_y/dy)^2 + (du_x/dy + du_y/dx)^2),
// the diameter of the strain rate's Mohr circle. Simple shear du_x/dy = s gives |s| (the gamma_dot of
// the DEM fits); a rigid rotation (du_x/dy = -du_y/dx) and an isotropic compaction give exactly 0, so a
// bed that turns with the drum or settles evenly does not count as sheared; pure strain
// du_x/dx = -du_y/dy = e gives 2|e|.
#include "kernels/math.hpp"

namespace gf {

KOKKOS_INLINE_FUNCTION Real deviatoric_shear_rate(Real uxx, Real uxy, Real uyx, Real uyy) {
  return kmath::sqrt(sqr(uxx - uyy) + sqr(uxy + uyx));
}

}  // namespace gf
