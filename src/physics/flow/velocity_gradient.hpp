#pragma once
// Cell-centred velocity gradient by central differences of the primitive velocity (ghosts filled
// with the viscous boundary values; one-sided next to vacuum), and the two shear-rate measures of the
// heating term.
#include "mesh/grid.hpp"
#include "physics/flow/flow_layout.hpp"

namespace gf::flow {

struct VelocityGradient {
  Real uxx, uxy, uyx, uyy;  // d u_x/dx, d u_x/dy, d u_y/dx, d u_y/dy
};

// Derivative of velocity component c along a line through the centre cell 0 with neighbours m, p
// (spacing h): central where both neighbours are filled, one-sided where one is vacuum, zero when
// both are. A vacuum cell's velocity is undefined (the primitives hold 0 there); differencing against
// it would invent a shear at every free surface and heat a bed that merely moves.
KOKKOS_INLINE_FUNCTION Real filled_difference(Real um, Real u0, Real up, bool m_filled, bool p_filled, Real h) {
  if (m_filled && p_filled) return (up - um) * Real(0.5) / h;
  if (p_filled) return (up - u0) / h;
  if (m_filled) return (u0 - um) / h;
  return Real(0);
}

// With a drum (kappa given), covered cells hold the wall velocity and count as filled: the shear
// against the moving wall heats the cells next to it.
KOKKOS_INLINE_FUNCTION VelocityGradient velocity_gradient(const Array4& W, const Grid& g, int k, int j, int i,
                                                          Real Phi_vacuum, const Array3& kappa = Array3()) {
  const bool eb = kappa.extent(0) > 0;
  const bool xm = W(wPhi, k, j, i - 1) > Phi_vacuum || (eb && kappa(k, j, i - 1) <= 0);
  const bool xp = W(wPhi, k, j, i + 1) > Phi_vacuum || (eb && kappa(k, j, i + 1) <= 0);
  const bool ym = W(wPhi, k, j - 1, i) > Phi_vacuum || (eb && kappa(k, j - 1, i) <= 0);
  const bool yp = W(wPhi, k, j + 1, i) > Phi_vacuum || (eb && kappa(k, j + 1, i) <= 0);
  return {filled_difference(W(wUx, k, j, i - 1), W(wUx, k, j, i), W(wUx, k, j, i + 1), xm, xp, g.dx),
          filled_difference(W(wUx, k, j - 1, i), W(wUx, k, j, i), W(wUx, k, j + 1, i), ym, yp, g.dy),
          filled_difference(W(wUy, k, j, i - 1), W(wUy, k, j, i), W(wUy, k, j, i + 1), xm, xp, g.dx),
          filled_difference(W(wUy, k, j - 1, i), W(wUy, k, j, i), W(wUy, k, j + 1, i), ym, yp, g.dy)};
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
