// The pressure solve of the all-speed step (flow_allspeed.hpp, step 3): the carried pressure and
// Newton on Phi_eos(p) + dt^2 L p = b with MG-preconditioned CG.
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "io/text_format.hpp"
#include "kernels/closures.hpp"
#include "kernels/eos_inverse.hpp"
#include "physics/flow/allspeed_faces.hpp"
#include "physics/flow/flow_allspeed.hpp"
#include "physics/state_check.hpp"
#include "solvers/vector_ops.hpp"

namespace gf {

using namespace flow;
using allspeed::Faces;
using allspeed::face_box;
using allspeed::pressure_faces;

namespace {

// A row whose dPhi/dp exceeds its couplings by this factor is solved on its own (its neighbours'
// corrections change its own by less than 1/kStiffRow of theirs).
constexpr Real kStiffRow = 1e12;
constexpr Real kRoundOff = 2.220446049250313e-16;  // double's epsilon

}  // namespace

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::prepare_pressure(const Array4& W) const {
  const Array4 P = P_;
  const Material mat = setup_.material;
  const bool known = pressure_known_;
  par_for("allspeed_prepare_pressure", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real T = W(wT, k, j, i);
    if (!known) {
      P(0, k, j, i) = W(wP, k, j, i);
    } else if (T != P(1, k, j, i)) {
      const Real Phi = W(wPhi, k, j, i);
      const Real G = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing));
      P(0, k, j, i) = max2(P(0, k, j, i) + Phi * G * (T - P(1, k, j, i)), Real(0));
    }
    P(1, k, j, i) = T;
  });
  pressure_known_ = true;
  fill_pressure_ghosts();
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::fill_pressure_ghosts() const {
  fill_ghosts(setup_.grid, setup_.bc, allspeed::scalar_parity(), P_);
}

// r = b - Phi_eos(p) - T p over the interior; a = dPhi/dp; local rows and their own corrections.
// Returns the largest |r| relative to its cell's tolerance over the cells that are not
// pressureless (converged: <= 1), and the smallest Phi a pressureless cell keeps (negative: the
// step empties it, no pressure can help).
template <bool kSeg>
typename FlowAllSpeedStep<kSeg>::NewtonResidual FlowAllSpeedStep<kSeg>::newton_residual(const Array4& W,
                                                                                        const Real p_scale) const {
  const Grid g = setup_.grid;
  const Faces pf = pressure_faces(setup_, eb_, Mx_, My_);
  const Material mat = setup_.material;
  const Array4 P = P_;
  const Array3 b = b_, r = r_, a = a_, dp = dp_;
  const IArray3 local = local_;
  const Real wx = wx_, wy = wy_;
  Real rmax = 0;
  par_reduce("allspeed_newton_residual", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) {
    const Real p = P(0, k, j, i);
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) {  // covered: no material, no pressure
      r(k, j, i) = 0;
      a(k, j, i) = 0;
      dp(k, j, i) = 0;
      local(k, j, i) = 2;
      return;
    }
    // Per unit cell volume: couplings A_f dt^2 / (V h_f) = aperture dt^2 / (kappa h^2).
    Real Tp = 0, wsum = 0, wTp_abs = 0;
    for (int d = 0; d < 2; ++d)
      for (int s = -1; s <= 1; s += 2) {
        int jn, in;
        if (!pf.neighbour(d, s, j, i, jn, in)) continue;
        const Real w = pf.side_aperture(d, s, k, j, i) * (d == 0 ? wx : wy) / kap;
        wsum += w;
        Tp += w * (p - P(0, k, jn, in));
        wTp_abs += w * (kmath::fabs(p) + kmath::fabs(P(0, k, jn, in)));
      }
    const Real T = W(wT, k, j, i);
    const Real Pm = phimax(W(wC, k, j, i), mat.packing);
    const Real avail = b(k, j, i) - Tp;  // the Phi the cell ends with at this pressure field
    const bool pressureless = p <= 0 && avail <= (T > 0 ? Real(0) : mat.Phi0);
    if (pressureless) {
      r(k, j, i) = avail;  // its Phi (the failure check reads it), not a residual
      a(k, j, i) = 0;
      dp(k, j, i) = 0;
      local(k, j, i) = 2;
      return;
    }
    if (wsum == 0 && !(avail < Pm)) {
      // No face of the cell is in the solve (a small cut cell whose faces are all explicit), so its
      // pressure moves no mass this step; overfilled by the explicit fluxes (the state
      // redistribution after the update spreads that), no pressure solves its row. Newton drove p
      // to 1e160 and its slope to 0, a singular row (a drum at 10 rev/s). Its pressure stays.
      r(k, j, i) = 0;
      a(k, j, i) = 0;
      dp(k, j, i) = 0;
      local(k, j, i) = 1;
      return;
    }
    const Real Phi = Phi_from_pressure(p, T, Pm, mat.Phi0, mat.T0, avail);
    const Real res = avail - Phi;
    const Real dPdp = dPhi_dpressure(p, T, Pm, mat.Phi0, mat.T0);
    r(k, j, i) = res;
    a(k, j, i) = dPdp;
    const bool stiff = dPdp > kStiffRow * wsum;
    local(k, j, i) = stiff ? 1 : 0;
    dp(k, j, i) = stiff ? res / (dPdp + wsum) : Real(0);
    // Tolerance: the round-off of the residual's own terms, or a pressure error of 1e-15 of the
    // largest pressure, whichever is larger. A tolerance on Phi alone left pressure errors of
    // r / (dPhi/dp), 50x larger in a packed bed, which kicked a resting bed to 1e-11 m/s.
    const Real round = 4 * kRoundOff * (kmath::fabs(b(k, j, i)) + Phi + wTp_abs);
    const Real tol = round + Real(1e-15) * p_scale * (dPdp + wsum);
    acc = max2(acc, kmath::fabs(res) / tol);
  }, Kokkos::Max<Real>(rmax));
  Real min_free = 1e30;
  // Small cut cells (kappa < 1/2) may overshoot: the state redistribution after the update merges
  // them with their neighbours, as after each explicit stage (the bounds are checked after it).
  par_reduce("allspeed_pressureless_min", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) {
    if (local(k, j, i) == 2 && pf.volume(k, j, i) >= Real(0.5)) acc = min2(acc, r(k, j, i));
  }, Kokkos::Min<Real>(min_free));
  return {rmax, min_free};
}

// The CG system of the rows that are not local: a local neighbour's correction is known, so its
// coupling moves to the right-hand side and stays on the diagonal (symmetric elimination).
template <bool kSeg>
void FlowAllSpeedStep<kSeg>::assemble_newton_system() const {
  const Grid g = setup_.grid;
  const Faces pf = pressure_faces(setup_, eb_, Mx_, My_);
  const IArray3 local = local_;
  const Array3 opa = op_.a, opx = op_.wx, opy = op_.wy, a = a_, r = r_, dp = dp_, rhs = rhs_;
  const Real wx = wx_, wy = wy_;
  par_for("allspeed_newton_faces_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    // Face i couples i-1 and i; the periodic wrap face is the first one (cell_stencil.hpp).
    int jn, in;
    const bool open = i < pf.iu && pf.neighbour(0, -1, j, i, jn, in);
    opx(k, j, i) = open && local(k, j, i) == 0 && local(k, jn, in) == 0 ? pf.aperture(0, k, j, i) * wx : Real(0);
  });
  par_for("allspeed_newton_faces_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    int jn, in;
    const bool open = j < pf.ju && pf.neighbour(1, -1, j, i, jn, in);
    opy(k, j, i) = open && local(k, j, i) == 0 && local(k, jn, in) == 0 ? pf.aperture(1, k, j, i) * wy : Real(0);
  });
  par_for("allspeed_newton_cells", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (local(k, j, i) != 0) {
      opa(k, j, i) = 1;
      rhs(k, j, i) = 0;
      return;
    }
    // The row times the cell's volume fraction: symmetric (couplings aperture dt^2 / h^2).
    const Real kap = pf.volume(k, j, i);
    Real diag = kap * a(k, j, i), f = kap * r(k, j, i);
    for (int d = 0; d < 2; ++d)
      for (int s = -1; s <= 1; s += 2) {
        int jn, in;
        if (!pf.neighbour(d, s, j, i, jn, in) || local(k, jn, in) == 0) continue;
        const Real w = pf.side_aperture(d, s, k, j, i) * (d == 0 ? wx : wy);
        diag += w;
        f += w * dp(k, jn, in);
      }
    opa(k, j, i) = diag;
    rhs(k, j, i) = f;
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::newton_update(const Array3& x) const {
  const Array4 P = P_;
  const Array3 dp = dp_;
  const IArray3 local = local_;
  par_for("allspeed_newton_update", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const int l = local(k, j, i);
    if (l == 2) {
      P(0, k, j, i) = 0;
      return;
    }
    P(0, k, j, i) = max2(P(0, k, j, i) + (l == 1 ? dp(k, j, i) : x(k, j, i)), Real(0));
  });
}

template <bool kSeg>
PressureStepStats FlowAllSpeedStep<kSeg>::solve_pressure(const Array4& W, const Real dt) {
  const Grid& g = setup_.grid;
  wx_ = dt * dt / (g.dx * g.dx);
  wy_ = dt * dt / (g.dy * g.dy);
  prepare_pressure(W);  // p^n for the T the solve sees
  const Array4 P = P_;
  Real pmax = 0;
  par_reduce("allspeed_pmax", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& m) {
    m = max2(m, P(0, k, j, i));
  }, Kokkos::Max<Real>(pmax));
  // Round-off of b - Phi(p) - T p is that of its largest terms, Phi ~ 1 and the couplings ~ 4 w p.
  // Mass tolerance of a pressureless cell's Phi (the round-off of its largest terms, Phi ~ 1 and the
  // couplings ~ 4 w p); the Newton iteration has its own per cell (newton_residual).
  const double tol = 1e-14 * (1 + 4 * std::fmax(wx_, wy_) * pmax);
  SolveControls ctl;
  ctl.rtol = 1e-6;  // inexact Newton: each direction to 1e-6, the residual to its tolerance
  ctl.atol = 1e-3 * kRoundOff;
  ctl.max_iterations = setup_.solver_max_iterations;
  PressureStepStats st;
  const int max_newton = 50;
  NewtonResidual res{};
  for (int it = 0;; ++it) {
    res = newton_residual(W, pmax);
    st.residual = res.max_residual;
    if (!std::isfinite(res.max_residual))
      throw NumericalError("implicit pressure step: the mass residual is not finite");
    if (res.max_residual <= 1) break;
    if (it == max_newton)
      throw NumericalError("implicit pressure step: Newton did not converge in " + std::to_string(max_newton) +
                           " iterations (mass residual " + io::format_double(res.max_residual) +
                           " times its tolerance)");
    assemble_newton_system();
    mg_.setup(op_);
    set_zero(g.interior(), x_);
    const SolveStats s = solve_mg_pcg(op_, mg_, rhs_, x_, ws_, ctl);
    if (!s.converged)
      throw NumericalError("implicit pressure step: the Newton system's CG did not converge (relative residual " +
                           io::format_double(s.rel_residual) + " after " + std::to_string(s.iterations) + ")");
    st.cg_iterations += s.iterations;
    newton_update(x_);
    fill_pressure_ghosts();
    ++st.newton_iterations;
  }
  if (res.min_pressureless_Phi < -tol) {
    const IArray3 local = local_;
    const Array3 r = r_, b = b_;
    const Faces pf = pressure_faces(setup_, eb_, Mx_, My_);
    const auto cell = first_cell_where("allspeed_emptied_cell", g, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      return local(k, j, i) == 2 && pf.volume(k, j, i) >= Real(0.5) && r(k, j, i) < -tol;
    });
    std::string where;
    if (cell) {
      const int jj = cell->j + g.ng, ii = cell->i + g.ng;
      auto at = [&](const Array4& v, int c) {
        Real x;
        Kokkos::deep_copy(x, Kokkos::subview(v, c, 0, jj, ii));
        return x;
      };
      Real bv;
      Kokkos::deep_copy(bv, Kokkos::subview(b, 0, jj, ii));
      where = " in cell i = " + std::to_string(cell->i) + ", j = " + std::to_string(cell->j) + " (Phi = " +
              io::format_double(at(W, wPhi)) + ", u = " + io::format_double(at(W, wUx)) + ", " +
              io::format_double(at(W, wUy)) + ", after the explicit fluxes " + io::format_double(bv) + ")";
    }
    throw NumericalError("implicit pressure step: a cell would end with Phi = " +
                         io::format_double(res.min_pressureless_Phi) + where +
                         ": its explicit outflow exceeds its content and no pressure can refill it (step too large)");
  }
  fill_pressure_ghosts();
  return st;
}


// Explicit instantiation of the members defined here (the class itself is instantiated in
// flow_allspeed.cpp).
#define GF_ALLSPEED_NEWTON_MEMBERS(S)                                                                      \
  template void FlowAllSpeedStep<S>::prepare_pressure(const Array4&) const;                                \
  template void FlowAllSpeedStep<S>::fill_pressure_ghosts() const;                                         \
  template FlowAllSpeedStep<S>::NewtonResidual FlowAllSpeedStep<S>::newton_residual(const Array4&, Real) const; \
  template void FlowAllSpeedStep<S>::assemble_newton_system() const;                                       \
  template void FlowAllSpeedStep<S>::newton_update(const Array3&) const;                                   \
  template PressureStepStats FlowAllSpeedStep<S>::solve_pressure(const Array4&, Real);
GF_ALLSPEED_NEWTON_MEMBERS(false)
GF_ALLSPEED_NEWTON_MEMBERS(true)
#undef GF_ALLSPEED_NEWTON_MEMBERS

}  // namespace gf
