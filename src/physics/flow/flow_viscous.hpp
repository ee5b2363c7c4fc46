#pragma once
// Implicit viscous stress and heat conduction (backward Euler, coefficients lagged over the step).
//
// Momentum: (Phi V/dt) u + dE/du = (Phi V/dt) u*, where E(u) is the discrete viscous energy
//   symmetric: E = 1/2 sum_xfaces w V 2 eta (Dx ux)^2 + 1/2 sum_yfaces w V 2 eta (Dy uy)^2
//                + 1/2 sum_nodes  w V eta (Dy ux + Dx uy)^2          (2 eta D:D)
//                + 1/2 sum_nodes  w V eta ((hg ux / 2dy)^2 + (hg uy / 2dx)^2)
//   (hg: the node's hourglass difference u_ur - u_lr - u_ul + u_ll, so that its (Dy ux)^2 and
//   (Dx uy)^2 parts are the compact face sums: the node mean alone leaves a column-alternating
//   u_x free; zero for linear fields and rigid rotation)
//   gradient:  E = 1/2 sum_faces  w V eta |D_n u|^2                   (eta grad u : grad u)
// with compact normal differences at faces and 4-cell differences at nodes, ghosts given by the
// boundary conditions, and w = 1/2 on wall faces/nodes (their dual cell is half a cell). The
// operator is assembled matrix-free as the gradient of E, ghosts folded back by the adjoint of the
// ghost fill, so it is symmetric positive definite by construction; rigid rotation costs nothing
// in the symmetric form (no stress, no heating). PCG with one scalar multigrid V-cycle per
// component (a Laplacian-like approximation of the blocks) as preconditioner, started from u* plus
// the viscous rate of the last two steps extrapolated (setup.extrapolate_guess), else from u*.
// Conduction: (Phi V/dt) T - 3/2 div(lambda grad T) = (Phi V/dt) T*, adiabatic walls.
#include <memory>

#include "mesh/embedded_boundary.hpp"
#include "physics/flow/flow_scene.hpp"
#include "solvers/cell_operator.hpp"
#include "solvers/balancing.hpp"
#include "solvers/multigrid.hpp"
#include "solvers/pcg.hpp"
#include "solvers/rate_extrapolation.hpp"

namespace gf {

class FlowViscousSolver {
 public:
  // With a drum (setup.drum), eb is its cut-cell geometry: faces count by their open aperture, nodes
  // touching covered cells drop out, and each cut cell feels the moving wall through a friction term
  // eta L |u - u_wall|^2 / (2 d) in E (d: centroid-to-wall distance), covered cells are identity rows.
  // Coulomb walls (setup.wall_coulomb) replace the tangential part by k_t |u_t - u_wall,t|^2 / 2 with
  // k_t = min(eta L / d, mu p L / |slip|), slip and p lagged from the start of the step.
  FlowViscousSolver(const FlowSetup& setup, const EBGeometry& eb);

  // Boundary values of the velocity in W's ghost cells (components wUx, wUy): no-slip walls give the
  // wall velocity at the wall (linear extrapolation), free-slip mirrors, periodic copies.
  void fill_velocity_ghosts(const Array4& W) const;
  // One implicit step of size dt on U; W must hold the primitives of U (ghosts filled).
  FlowStepStats solve(const Array4& U, const Array4& W, Real dt);

  // y = A x for a 2-component velocity x (interior; ghosts of x are overwritten), for tests.
  void apply_momentum(const Array4& x, const Array4& y, bool homogeneous) const;
  void set_coefficients(const Array4& W, Real dt);  // eta, lambda, mass terms from primitives
  // Drum clear of the domain edge: apply_momentum skips ghost fill and fold (one kernel). Tests turn
  // it off to check both paths agree; turning it on where the edge is open is ignored.
  bool ghost_free_apply() const { return edge_covered_ && ghost_free_enabled_; }
  void enable_ghost_free_apply(bool on) { ghost_free_enabled_ = on; }
  // z = B r: the block preconditioner of the momentum solve (coefficients from set_coefficients).
  // Without periodic x both blocks share one V-cycle side by side; tests turn that off to compare.
  void precondition(const Array4& r, const Array4& z) const;
  // The implicit rates of the last steps behind the initial guesses (checkpoints save them).
  RateExtrapolation& velocity_rates() { return vel_rates_; }
  RateExtrapolation& temperature_rates() { return T_rates_; }
  const RateExtrapolation& velocity_rates() const { return vel_rates_; }
  const RateExtrapolation& temperature_rates() const { return T_rates_; }
  void enable_stacked_preconditioner(bool on) {
    stacked_enabled_ = on;
    prec_ready_ = false;
  }

  // Parts of the solve. Public only because they launch kernels: CUDA rejects a device lambda in
  // a private or protected member function (docs/portability.md). Not for callers.
  void fill_bc(const Array4& V, int c0, bool homogeneous) const;
  void fold_ghosts(const Array4& F) const;
  void set_preconditioner_coefficients();  // prec_op_ (and stacked_op_) from eta_, mass_ and the walls
  void stack_preconditioner_blocks() const;  // prec_op_[0], [1] side by side into stacked_op_
  // The drum's rigid rotation as a balanced coarse mode of the momentum solve's preconditioner, where
  // a Coulomb wall lets it slip: set for the current coefficients (a = A z), or left off.
  bool rotation_mode_used() const { return rot_z_.extent(0) > 0; }
  void set_rotation_mode();
  void fill_rotation_mode() const;  // rot_z_: unit rotation about the axis, 0 in covered cells

 private:
  FlowSetup setup_;
  EBGeometry eb_;
  // Drum, per cut cell: friction coefficients normal (impermeability) and tangential to the wall,
  // and the wall velocity. No-slip: both equal; Coulomb: the tangential one lagged so that the
  // traction is at most mu p L.
  Array3 wall_w_, wall_wt_, wall_ux_, wall_uy_;
  bool edge_covered_ = false;  // drum: every cell on the domain edge covered (set in the constructor)
  bool ghost_free_enabled_ = true;
  Array3 eta_, lambda_, mass_;
  Array4 vel_, rhs_, force_, T_, rhsT_;
  CellOperator prec_op_[2], cond_op_;
  mutable Multigrid prec_mg_[2];
  Multigrid cond_mg_;
  mutable bool prec_ready_ = false;  // the V-cycles are set up for the current coefficients
  bool stacked_enabled_ = true;
  // The two blocks on one 2 nx x ny grid, one V-cycle for both (not with periodic x).
  bool stacked_ = false;
  CellOperator stacked_op_;
  mutable Multigrid stacked_mg_;
  Array3 stacked_r_, stacked_z_;
  PcgWorkspace ws_vel_, ws_T_;
  Array4 zero_, affine0_;  // wall values of the momentum operator (A applied to 0)
  // Coulomb drum, symmetric stress: rigid rotation about the axis costs no viscous work and, with a
  // frictionless wall, is held only by the mass term (no V-cycle sees it; at T_floor 1e-20 the
  // 24x24 drum's CG did not converge in 1000 iterations). Empty otherwise.
  Array4 rot_z_, rot_az_;
  BalancedMode rot_mode_;
  RateExtrapolation vel_rates_, T_rates_;  // empty without setup.extrapolate_guess
};

}  // namespace gf
