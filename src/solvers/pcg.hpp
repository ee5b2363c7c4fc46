#pragma once
// Preconditioned conjugate gradients, generic over the operator and the preconditioner. Vectors are
// multi-component fields (component, k, j, i) over one box, so a coupled 2-component viscous operator
// with a block-diagonal preconditioner uses the same code as a scalar one.
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "solvers/vector_ops.hpp"

namespace gf {

struct SolveControls {
  double rtol = 1e-8;  // stop when ||r|| <= rtol ||b|| ...
  double atol = 0;     // ... or ||r|| <= atol
  int max_iterations = 200;
  // ... or ||r|| <= rtol ||r0|| when set: for warm starts far from a small solution (||r0|| >> ||b||),
  // where rtol ||b|| lies below the round-off reachable from r0 and CG would stagnate there.
  bool rtol_of_initial_residual = false;
};

struct SolveStats {
  int iterations = 0;
  double residual0 = 0;     // ||b - A x0|| for the warm start x0
  double residual = 0;      // ||b - A x|| (the recursively updated one)
  double rel_residual = 0;  // residual / ||b||
  bool converged = false;
};

// CG vectors; sized like the solution, reused between solves (no allocation once sized).
struct PcgWorkspace {
  Array4 r, z, p, q;
  void reserve(int ncomp, int nk, int nj, int ni);
  void reserve_like(const Array4& v) { reserve(v.extent_int(0), v.extent_int(1), v.extent_int(2), v.extent_int(3)); }
};

// Solves A x = b from the warm start x. apply_op(in, out): out = A in; apply_prec(r, z): z = M r;
// both on the cells of box, for every component, and both symmetric positive definite.
// ws is sized like b on first use and reused afterwards.
// Not converging within max_iterations is reported in the stats (the caller decides); a breakdown
// (non-positive curvature or non-finite numbers) throws NumericalError.
template <class ApplyOp, class ApplyPrec>
SolveStats pcg(const Box& box, const ApplyOp& apply_op, const ApplyPrec& apply_prec, const Array4& b,
               const Array4& x, PcgWorkspace& ws, const SolveControls& controls) {
  ws.reserve_like(b);
  SolveStats st;
  const double bnorm = std::sqrt(dot(box, b, b));
  if (!std::isfinite(bnorm)) throw NumericalError("pcg: right-hand side is not finite");
  if (bnorm == 0) {  // SPD: the solution is exactly zero
    set_zero(box, x);
    st.converged = true;
    return st;
  }
  const double tol_b = std::fmax(controls.rtol * bnorm, controls.atol);

  apply_op(x, ws.q);
  subtract(box, b, ws.q, ws.r);
  double rr = dot(box, ws.r, ws.r);
  st.residual0 = st.residual = std::sqrt(rr);
  st.rel_residual = st.residual / bnorm;
  const double tol = controls.rtol_of_initial_residual ? std::fmax(tol_b, controls.rtol * st.residual0) : tol_b;
  if (!std::isfinite(rr)) throw NumericalError("pcg: initial residual is not finite");
  if (st.residual <= tol) {
    st.converged = true;
    return st;
  }
  apply_prec(ws.r, ws.z);
  double rz = dot(box, ws.r, ws.z);
  copy(box, ws.z, ws.p);
  for (int it = 1; it <= controls.max_iterations; ++it) {
    apply_op(ws.p, ws.q);
    const double pq = dot(box, ws.p, ws.q);
    if (!(pq > 0) || !(rz > 0)) {
      throw NumericalError("pcg: breakdown at iteration " + std::to_string(it) + " (p.Ap = " +
                           std::to_string(pq) + ", r.z = " + std::to_string(rz) +
                           "): operator or preconditioner not SPD");
    }
    const double alpha = rz / pq;
    rr = cg_step(box, alpha, ws.p, ws.q, x, ws.r);
    st.iterations = it;
    st.residual = std::sqrt(rr);
    st.rel_residual = st.residual / bnorm;
    if (!std::isfinite(rr)) throw NumericalError("pcg: residual not finite at iteration " + std::to_string(it));
    if (st.residual <= tol) {
      st.converged = true;
      break;
    }
    apply_prec(ws.r, ws.z);
    const double rz_new = dot(box, ws.r, ws.z);
    add_scaled_into(box, ws.z, rz_new / rz, ws.p);
    rz = rz_new;
  }
  return st;
}

}  // namespace gf
