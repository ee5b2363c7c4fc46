#include "physics/flow/flow_viscous.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "kernels/closures.hpp"
#include "physics/flow/viscous_force.hpp"
#include "physics/state_check.hpp"
#include "solvers/vector_ops.hpp"

namespace gf {

using namespace flow;
using viscous_detail::ViscousForce;

namespace {

// A solve that did not reach its tolerance is a numerical failure of the step (exit code 3).
void require_converged(const char* what, const SolveStats& s) {
  if (!s.converged)
    throw NumericalError(std::string(what) + " solve did not converge: relative residual " +
                         std::to_string(s.rel_residual) + " after " + std::to_string(s.iterations) + " iterations");
}

// Uncovered cells in the outermost ring of the interior. A free function: CUDA allows no device
// lambda in a constructor.
long long open_edge_cells(const Grid& g, const Array3& kap) {
  return count_cells_where("visc_edge_cells_open", g, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const bool edge = i == g.ng || i == g.ng + g.nx - 1 || j == g.ng || j == g.ng + g.ny - 1;
    return edge && kap(k, j, i) > 0;
  });
}

}  // namespace

FlowViscousSolver::FlowViscousSolver(const FlowSetup& setup, const EBGeometry& eb) : setup_(setup), eb_(eb) {
  const Grid& g = setup.grid;
  if (setup.drum) {
    wall_w_ = Array3("visc_wall_w", g.nk(), g.nj(), g.ni());
    wall_wt_ = Array3("visc_wall_wt", g.nk(), g.nj(), g.ni());
    wall_ux_ = Array3("visc_wall_ux", g.nk(), g.nj(), g.ni());
    wall_uy_ = Array3("visc_wall_uy", g.nk(), g.nj(), g.ni());
  }
  if (g.nz > 1) throw InputError("the implicit viscous solver is 2D only (grid.nz = 1)");
  if (setup.drum) {
    // A drum whose wall stays clear of the outermost cells (the tumbler keeps three covered cells of
    // margin) never reaches a ghost from an uncovered cell: apply_momentum can skip the ghosts.
    edge_covered_ = open_edge_cells(g, eb.kappa) == 0;
    if (setup.wall_coulomb && setup.stress == ViscousStress::Symmetric) {
      rot_z_ = Array4("visc_rotation_mode", 2, g.nk(), g.nj(), g.ni());
      rot_az_ = Array4("visc_rotation_mode_Az", 2, g.nk(), g.nj(), g.ni());
      fill_rotation_mode();
    }
  }
  // One red-black sweep before and after the coarse correction: a weaker V-cycle (factor 0.24 against
  // 0.11 on a Poisson square) but half the launches, and these small-grid solves are launch-bound.
  // Measured over 514 steps of the developed 24x24 tumbler (1 thread): 4.8 s -> 3.55 s, 25 -> 28 CG
  // iterations per step; 48x48 tumbler step 66 -> 36 ms; 128x64 dam break 56 -> 51 ms.
  MultigridOptions mg_options;
  mg_options.pre_sweeps = mg_options.post_sweeps = 1;
  for (auto& mg : prec_mg_) mg = Multigrid(mg_options);
  cond_mg_ = Multigrid(mg_options);
  // Both velocity blocks side by side on one 2 nx x ny grid (no coupling across the seam): one
  // V-cycle, half the kernel launches. The seam must stay between coarse cells on every level it
  // is coarsened across: at most 1 + (factors 2 in nx) levels. Periodic x would wrap one block into
  // the other: two V-cycles there.
  stacked_ = setup.bc.lo[0] != BoundaryKind::Periodic;
  if (stacked_) {
    Grid gs = g;
    gs.nx = 2 * g.nx;
    stacked_op_ = CellOperator::zeros(gs, false, setup.bc.lo[1] == BoundaryKind::Periodic);
    MultigridOptions so = mg_options;
    so.max_levels = 1;
    for (int n = g.nx; n % 2 == 0; n /= 2) ++so.max_levels;
    stacked_mg_ = Multigrid(so);
    stacked_r_ = Array3("visc_stacked_r", gs.nk(), gs.nj(), gs.ni());
    stacked_z_ = Array3("visc_stacked_z", gs.nk(), gs.nj(), gs.ni());
  }
  eta_ = Array3("visc_eta", g.nk(), g.nj(), g.ni());
  lambda_ = Array3("visc_lambda", g.nk(), g.nj(), g.ni());
  mass_ = Array3("visc_mass", g.nk(), g.nj(), g.ni());
  vel_ = Array4("visc_vel", 2, g.nk(), g.nj(), g.ni());
  rhs_ = Array4("visc_rhs", 2, g.nk(), g.nj(), g.ni());
  force_ = Array4("visc_force", 2, g.nk(), g.nj(), g.ni());
  T_ = Array4("cond_T", 1, g.nk(), g.nj(), g.ni());
  rhsT_ = Array4("cond_rhs", 1, g.nk(), g.nj(), g.ni());
  const bool px = setup.bc.lo[0] == BoundaryKind::Periodic, py = setup.bc.lo[1] == BoundaryKind::Periodic;
  for (auto& op : prec_op_) op = CellOperator::zeros(g, px, py);
  cond_op_ = CellOperator::zeros(g, px, py);
  ws_vel_.reserve(2, g.nk(), g.nj(), g.ni());
  ws_T_.reserve(1, g.nk(), g.nj(), g.ni());
  zero_ = Array4("visc_zero", 2, g.nk(), g.nj(), g.ni());
  affine0_ = Array4("visc_affine0", 2, g.nk(), g.nj(), g.ni());
  if (setup.extrapolate_guess) {
    vel_rates_ = RateExtrapolation("visc", 2, g.nk(), g.nj(), g.ni());
    T_rates_ = RateExtrapolation("cond", 1, g.nk(), g.nj(), g.ni());
  }
}

void FlowViscousSolver::fill_bc(const Array4& V, int c0, bool homogeneous) const {
  const Grid g = setup_.grid;
  for (int d = 0; d < 2; ++d) {
    const int n = d == 0 ? g.nx : g.ny, lo = g.ng;
    for (int side = 0; side < 2; ++side) {
      const BoundaryKind kind = side == 0 ? setup_.bc.lo[d] : setup_.bc.hi[d];
      const bool noslip = setup_.wall_slip[d][side] == WallSlip::NoSlip;
      const Real uw = homogeneous ? Real(0) : setup_.wall_velocity[d][side];
      const int g0 = side == 0 ? 0 : lo + n;
      const bool low = side == 0;
      const Box b = d == 0 ? Box{0, g.nk(), g.ng, g.ng + g.ny, g0, g0 + g.ng} : Box{0, g.nk(), g0, g0 + g.ng, 0, g.ni()};
      par_for("visc_fill_bc", b, KOKKOS_LAMBDA(const int k, const int j, const int i) {
        const int x = d == 0 ? i : j;
        int src;
        if (kind == BoundaryKind::Periodic) src = low ? x + n : x - n;
        else if (kind == BoundaryKind::Wall) src = low ? 2 * lo - 1 - x : 2 * (lo + n) - 1 - x;
        else src = low ? lo : lo + n - 1;
        const int si = d == 0 ? src : i, sj = d == 0 ? j : src;
        for (int c = 0; c < 2; ++c) {
          const Real v = V(c0 + c, k, sj, si);
          Real out = v;
          if (kind == BoundaryKind::Wall) {
            if (c == d) out = -v;                           // no flow through the wall
            else out = noslip ? 2 * uw - v : v;             // tangential: wall velocity, or free slip
          }
          V(c0 + c, k, j, i) = out;
        }
      });
    }
  }
}

void FlowViscousSolver::fill_velocity_ghosts(const Array4& W) const { fill_bc(W, wUx, false); }

void FlowViscousSolver::fold_ghosts(const Array4& F) const {
  // Adjoint of fill_bc (homogeneous part), in reverse order: y rows first, then x columns.
  const Grid g = setup_.grid;
  for (int d = 1; d >= 0; --d) {
    const int n = d == 0 ? g.nx : g.ny, lo = g.ng;
    for (int side = 0; side < 2; ++side) {
      const BoundaryKind kind = side == 0 ? setup_.bc.lo[d] : setup_.bc.hi[d];
      const bool noslip = setup_.wall_slip[d][side] == WallSlip::NoSlip;
      const bool low = side == 0;
      // Only the first ghost layer carries forces (the stencil reaches one cell out).
      const int x = low ? lo - 1 : lo + n;
      const Box b = d == 0 ? Box{0, g.nk(), g.ng, g.ng + g.ny, x, x + 1} : Box{0, g.nk(), x, x + 1, 0, g.ni()};
      par_for("visc_fold_ghosts", b, KOKKOS_LAMBDA(const int k, const int j, const int i) {
        const int xx = d == 0 ? i : j;
        int src;
        if (kind == BoundaryKind::Periodic) src = low ? xx + n : xx - n;
        else if (kind == BoundaryKind::Wall) src = low ? 2 * lo - 1 - xx : 2 * (lo + n) - 1 - xx;
        else src = low ? lo : lo + n - 1;
        const int si = d == 0 ? src : i, sj = d == 0 ? j : src;
        for (int c = 0; c < 2; ++c) {
          Real s = 1;
          if (kind == BoundaryKind::Wall) s = (c == d || noslip) ? Real(-1) : Real(1);
          F(c, k, sj, si) += s * F(c, k, j, i);
          F(c, k, j, i) = 0;
        }
      });
    }
  }
}

void FlowViscousSolver::apply_momentum(const Array4& x, const Array4& y, bool homogeneous) const {
  const Grid g = setup_.grid;
  ViscousForce vf;
  vf.V = x;
  vf.eta = eta_;
  vf.g = g;
  vf.symmetric = setup_.stress == ViscousStress::Symmetric;
  vf.periodic[0] = setup_.bc.lo[0] == BoundaryKind::Periodic;
  vf.periodic[1] = setup_.bc.lo[1] == BoundaryKind::Periodic;
  if (setup_.drum) {
    vf.eb = true;
    vf.homogeneous = homogeneous;
    vf.kappa = eb_.kappa;
    vf.ax = eb_.ax;
    vf.ay = eb_.ay;
    vf.wall_w = wall_w_;
    vf.wall_wt = wall_wt_;
    vf.coulomb = setup_.wall_coulomb;
    vf.wnx = eb_.wnx;
    vf.wny = eb_.wny;
    vf.wall_ux = wall_ux_;
    vf.wall_uy = wall_uy_;
  }
  const bool drum = setup_.drum;
  const Array3 kap = eb_.kappa;
  const Array3 m = mass_;
  if (ghost_free_apply()) {
    // No cell the stencil reaches from an uncovered cell is a ghost: no ghost fill, no fold, one kernel.
    par_for("visc_apply_embedded", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      Real fx = 0, fy = 0;
      if (kap(k, j, i) > 0) vf(k, j, i, fx, fy);
      y(0, k, j, i) = m(k, j, i) * x(0, k, j, i) + fx;
      y(1, k, j, i) = m(k, j, i) * x(1, k, j, i) + fy;
    });
    return;
  }
  fill_bc(x, 0, homogeneous);
  const Array4 F = force_;
  Kokkos::deep_copy(F, 0.0);
  // Interior plus the first ghost ring, whose forces the fold returns to the cells they mirror.
  const Box ring{0, g.nk(), g.ng - 1, g.ng + g.ny + 1, g.ng - 1, g.ng + g.nx + 1};
  par_for("visc_force", ring, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real fx = 0, fy = 0;
    if (!drum || kap(k, j, i) > 0) vf(k, j, i, fx, fy);
    F(0, k, j, i) = fx;
    F(1, k, j, i) = fy;
  });
  fold_ghosts(F);
  par_for("visc_apply", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    y(0, k, j, i) = m(k, j, i) * x(0, k, j, i) + F(0, k, j, i);
    y(1, k, j, i) = m(k, j, i) * x(1, k, j, i) + F(1, k, j, i);
  });
}

void FlowViscousSolver::set_coefficients(const Array4& W, Real dt) {
  prec_ready_ = false;
  const Grid g = setup_.grid;
  const Material mat = setup_.material;
  const Regularisation reg = setup_.reg;
  const Real floor = setup_.Phi_mass_floor, vol = g.dx * g.dy;
  const Array3 eta = eta_, lam = lambda_, m = mass_;
  par_for("visc_coefficients", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = W(wPhi, k, j, i), T = W(wT, k, j, i);
    const Real G = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing));
    const Real py = p_yield(Phi, G, mat);
    eta(k, j, i) = viscosity(Phi, T, G, py, mat, reg);
    lam(k, j, i) = conductivity(Phi, T, G, py, mat, reg);
    m(k, j, i) = max2(Phi, floor) * vol / dt;
  });
  if (setup_.drum) {
    const EBGeometry eb = eb_;
    const Array3 ww = wall_w_, wwt = wall_wt_, wux = wall_ux_, wuy = wall_uy_;
    const CircleWall wall = setup_.drum_wall;
    const Real om = setup_.omega, hmin = Real(0.1) * (g.dx < g.dy ? g.dx : g.dy);
    const bool coulomb = setup_.wall_coulomb;
    const Real mu = setup_.wall_friction_coefficient;
    par_for("visc_eb_coefficients", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real kap = eb.kappa(k, j, i);
      if (kap <= 0) {  // covered: an identity row, decoupled by zero apertures
        m(k, j, i) = 1;
        ww(k, j, i) = 0;
        return;
      }
      m(k, j, i) *= kap;
      const Real L = eb.wall_len(k, j, i);
      if (L > 0) {
        const Real dist = kmath::fabs((eb.vcx(k, j, i) - eb.wcx(k, j, i)) * eb.wnx(k, j, i) +
                                      (eb.vcy(k, j, i) - eb.wcy(k, j, i)) * eb.wny(k, j, i));
        ww(k, j, i) = eta(k, j, i) * L / max2(dist, hmin);
        wux(k, j, i) = -om * (eb.wcy(k, j, i) - wall.yc);
        wuy(k, j, i) = om * (eb.wcx(k, j, i) - wall.xc);
        wwt(k, j, i) = ww(k, j, i);
        if (coulomb) {
          // Tangential slip at the start of the step; below 1e-9 m/s it is sticking (no-slip).
          const Real nx = eb.wnx(k, j, i), ny = eb.wny(k, j, i);
          const Real sx = W(wUx, k, j, i) - wux(k, j, i), sy = W(wUy, k, j, i) - wuy(k, j, i);
          const Real sn = sx * nx + sy * ny;
          const Real slip = kmath::sqrt(sqr(sx - sn * nx) + sqr(sy - sn * ny));
          const Real kc = mu * max2(W(wP, k, j, i), Real(0)) * L / max2(slip, Real(1e-9));
          wwt(k, j, i) = min2(ww(k, j, i), kc);
        }
      } else {
        ww(k, j, i) = 0;
        wwt(k, j, i) = 0;
      }
    });
  }
  set_preconditioner_coefficients();
  // Conduction: adiabatic walls (no coupling across them), periodic through the operator's flags.
  {
    const Array3 a = cond_op_.a, wx = cond_op_.wx, wy = cond_op_.wy;
    const bool drum = setup_.drum;
    const EBGeometry eb = eb_;
    par_for("cond_coefficients", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      // Adiabatic drum wall: conduction only through the open part of each face.
      const Real apx = drum ? eb.ax(k, j, i) : Real(1), apy = drum ? eb.ay(k, j, i) : Real(1);
      wx(k, j, i) = Real(1.5) * Real(0.5) * (lam(k, j, i - 1) + lam(k, j, i)) * g.dy / g.dx * apx;
      wy(k, j, i) = Real(1.5) * Real(0.5) * (lam(k, j - 1, i) + lam(k, j, i)) * g.dx / g.dy * apy;
      if (drum && i == g.ng + g.nx - 1) wx(k, j, i + 1) = 0;
      if (drum && j == g.ng + g.ny - 1) wy(k, j + 1, i) = 0;
      a(k, j, i) = m(k, j, i);
    });
  }
}

FlowStepStats FlowViscousSolver::solve(const Array4& U, const Array4& W, Real dt) {
  FlowStepStats st;
  const Grid g = setup_.grid;
  set_coefficients(W, dt);
  const Box box = g.interior();
  const Array3 mm = mass_;
  const Real mass_norm = std::sqrt(sum_over("visc_mass_norm", box, KOKKOS_LAMBDA(int k, int j, int i) { return mm(k, j, i) * mm(k, j, i); }));
  SolveControls ctl;
  ctl.rtol = setup_.solver_rtol;
  ctl.max_iterations = setup_.solver_max_iterations;

  // Momentum: warm start from u*, rhs = m u*.
  {
    const Array4 x = vel_, b = rhs_;
    const Array3 m = mass_;
    par_for("visc_rhs", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      x(0, k, j, i) = W(wUx, k, j, i);
      x(1, k, j, i) = W(wUy, k, j, i);
      b(0, k, j, i) = m(k, j, i) * W(wUx, k, j, i);
      b(1, k, j, i) = m(k, j, i) * W(wUy, k, j, i);
    });
    // Inhomogeneous wall values move to the rhs: b <- b - (A_affine(0)) so that A_hom x = b.
    const Array4 zero = zero_, a0 = affine0_;
    Kokkos::deep_copy(zero, 0.0);
    apply_momentum(zero, a0, false);
    par_for("visc_rhs_walls", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      b(0, k, j, i) -= a0(0, k, j, i);
      b(1, k, j, i) -= a0(1, k, j, i);
    });
    auto op = [&](const Array4& in, const Array4& out) { apply_momentum(in, out, true); };
    // The block V-cycles, balanced on the drum's rotation where a Coulomb wall lets it slip; both set
    // up only when CG iterates.
    bool mode_ready = false;
    auto block = [&](const Array4& r, const Array4& z) { precondition(r, z); };
    auto prec = [&](const Array4& r, const Array4& z) {
      if (!mode_ready) {
        set_rotation_mode();
        mode_ready = true;
      }
      rot_mode_.apply(box, block, r, z);
    };
    // Velocities below 1e-15 m/s are not resolved: a bed at rest to round-off needs no iterations.
    SolveControls vctl = ctl;
    vctl.atol = 1e-15 * mass_norm;
    // A near-rigid bed warm-started from u* (gravity's g dt everywhere) has ||b - A u*|| far above
    // ||b||: a 256x128 dam break's first step started at 6e3 ||b|| and stagnated at 5e-7 ||b||
    // after 400 iterations, 1e-10 below its start. Reducing the residual of the start u* by rtol
    // suffices; an extrapolated start is held to the same target, so it only saves iterations.
    if (setup_.extrapolate_guess && vel_rates_.known() > 0) {
      apply_momentum(x, ws_vel_.q, true);
      subtract(box, b, ws_vel_.q, ws_vel_.r);
      vctl.atol = std::fmax(vctl.atol, ctl.rtol * std::sqrt(dot(box, ws_vel_.r, ws_vel_.r)));
      vel_rates_.add_guess(box, x, dt);
    } else {
      vctl.rtol_of_initial_residual = true;
    }
    const SolveStats s = pcg(box, op, prec, b, x, ws_vel_, vctl);
    require_converged("viscous", s);
    st.viscous_iterations = s.iterations;
    st.viscous_residual = s.rel_residual;
    const Real vac = setup_.Phi_vacuum, idt = 1 / dt;
    const bool record = setup_.extrapolate_guess;
    const Array4 rate = vel_rates_.next_rate();
    par_for("visc_update", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real Phi = U(kPhi, k, j, i);
      const bool filled = Phi > vac;
      if (record) {
        rate(0, k, j, i) = (x(0, k, j, i) - W(wUx, k, j, i)) * idt;
        rate(1, k, j, i) = (x(1, k, j, i) - W(wUy, k, j, i)) * idt;
      }
      U(kMx, k, j, i) = filled ? Phi * x(0, k, j, i) : Real(0);
      U(kMy, k, j, i) = filled ? Phi * x(1, k, j, i) : Real(0);
    });
    if (record) vel_rates_.commit();
  }
  // Conduction.
  {
    const Array4 x = T_, b = rhsT_;
    const Array3 m = mass_;
    par_for("cond_rhs", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      x(0, k, j, i) = W(wT, k, j, i);
      b(0, k, j, i) = m(k, j, i) * W(wT, k, j, i);
    });
    if (setup_.extrapolate_guess) T_rates_.add_guess(box, x, dt);
    const CellOperator& cop = cond_op_;
    auto op = [&](const Array4& in, const Array4& out) {
      cop.apply(Kokkos::subview(in, 0, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL),
                Kokkos::subview(out, 0, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL));
    };
    bool prec_ready = false;
    auto prec = [&](const Array4& r, const Array4& z) {
      if (!prec_ready) {
        cond_mg_.setup(cond_op_);
        prec_ready = true;
      }
      cond_mg_.vcycle(Kokkos::subview(r, 0, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL),
                      Kokkos::subview(z, 0, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL));
    };
    SolveControls tctl = ctl;
    // T is resolved to the square of the velocity resolution (1e-15 m/s above): sqrt(T) is a speed
    // (fluctuations, sound), and the HLLC star speed between two resting dilute cells is of the order
    // of sqrt(T) times their relative pressure difference. A coarser tolerance leaves an unresolved T
    // that differs between columns (the red-black smoother is not shift-invariant) and so moves mass
    // between the columns of an x-uniform settled bed.
    tctl.atol = 1e-30 * mass_norm;
    const SolveStats s = pcg(box, op, prec, b, x, ws_T_, tctl);
    require_converged("conduction", s);
    st.conduction_iterations = s.iterations;
    st.conduction_residual = s.rel_residual;
    const Real vac = setup_.Phi_vacuum, idt = 1 / dt;
    const bool record = setup_.extrapolate_guess;
    const Array4 rate = T_rates_.next_rate();
    par_for("cond_update", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real Phi = U(kPhi, k, j, i);
      if (record) rate(0, k, j, i) = (x(0, k, j, i) - W(wT, k, j, i)) * idt;
      U(kPT, k, j, i) = Phi > vac ? Phi * max2(x(0, k, j, i), Real(0)) : Real(0);
    });
    if (record) T_rates_.commit();
  }
  return st;
}

}  // namespace gf
