#pragma once
// Upwind flux of a passive density advected by a prescribed face-normal velocity.
#include "kernels/reconstruct.hpp"

namespace gf {

KOKKOS_INLINE_FUNCTION Real upwind_flux(const FaceStates& q, Real un) {
  return un >= 0 ? un * q.left : un * q.right;
}

}  // namespace gf
