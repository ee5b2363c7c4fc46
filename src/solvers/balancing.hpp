#pragma once
// A one-vector coarse space added to a CG preconditioner by balancing (Mandel's balancing
// Neumann-Neumann form): with Q = z (z.Az)^-1 z^T and P = I - A Q,
//   B = P^T M P + Q
// is symmetric positive definite whenever M is, and solves the mode z exactly. For an operator with
// one near-null mode the smoother and coarse grids cannot see (the rigid rotation of a bed inside a
// frictionless circular wall: no viscous work, only the mass term holds it), M alone leaves CG an
// eigenvalue of order mass / viscosity; B removes it at the cost of two dot products and two updates
// per iteration (Az is computed once per operator).
#include "solvers/vector_ops.hpp"

namespace gf {

class BalancedMode {
 public:
  // Until set, apply() is M alone. z: the mode (sized like the solution; zero where the operator has identity rows), az = A z.
  // Throws NumericalError when z.Az is not positive and finite.
  void set(const Box& box, const Array4& z, const Array4& az);

  // out = B r, with apply_prec(in, out): out = M in. Uses one scratch vector sized like r.
  template <class ApplyPrec>
  void apply(const Box& box, const ApplyPrec& apply_prec, const Array4& r, const Array4& out) const {
    if (!active_) {
      apply_prec(r, out);
      return;
    }
    reserve_like(r);
    const Real alpha = dot(box, z_, r) / e_;            // Q r = alpha z
    add_scaled(box, r, -alpha, az_, s_);                // s = P r = r - alpha A z
    apply_prec(s_, out);                                // out = M P r
    const Real beta = dot(box, az_, out) / e_;          // Q A out = beta z
    axpy(box, alpha - beta, z_, out);                   // out = P^T M P r + Q r
  }

 private:
  void reserve_like(const Array4& r) const;
  bool active_ = false;
  Array4 z_, az_;
  mutable Array4 s_;
  Real e_ = 1;
};

}  // namespace gf
