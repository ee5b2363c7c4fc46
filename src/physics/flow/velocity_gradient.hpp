#pragma once
// Cell-centred velocity gradient by central differences of the primitive velocity (ghosts filled
// with the viscous boundary values), and the two shear-rate measures of the heating term.
#include "mesh/grid.hpp"
#include "physics/flow/flow_layout.hpp"

namespace gf::flow {

struct VelocityGradient {
  Real uxx, uxy, uyx, uyy;  // d u_x/dx, d u_x/dy, d u_y/dx, d u_y/dy
};

KOKKOS_INLINE_FUNCTION VelocityGradient velocity_gradient(const Array4& W, const Grid& g, int k, int j, int i) {
  const Real ix = Real(0.5) / g.dx, iy = Real(0.5) / g.dy;
  return {(W(wUx, k, j, i + 1) - W(wUx, k, j, i - 1)) * ix, (W(wUx, k, j + 1, i) - W(wUx, k, j - 1, i)) * iy,
          (W(wUy, k, j, i + 1) - W(wUy, k, j, i - 1)) * ix, (W(wUy, k, j + 1, i) - W(wUy, k, j - 1, i)) * iy};
}

// 2 D:D with D = (grad u + grad u^T)/2: zero under rigid rotation.
KOKKOS_INLINE_FUNCTION Real shear_rate2_symmetric(const VelocityGradient& d) {
  return 2 * (d.uxx * d.uxx + d.uyy * d.uyy) + sqr(d.uxy + d.uyx);
}

// |grad u|^2: the paper's literal heating eta grad u : grad u.
KOKKOS_INLINE_FUNCTION Real shear_rate2_gradient(const VelocityGradient& d) {
  return d.uxx * d.uxx + d.uxy * d.uxy + d.uyx * d.uyx + d.uyy * d.uyy;
}

}  // namespace gf::flow
