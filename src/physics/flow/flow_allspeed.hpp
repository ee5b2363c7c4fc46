#pragma once
// The all-speed pressure step (flow.pressure = "implicit"; ../shared/ALLSPEED.md): the pressure
// gradient and the pressure-driven mass flux at the end of the step, so the time step follows the
// material's speed and acceleration, not the packed bed's sound speed.
//
// One step n -> n+1 (FlowScene::advance calls the stages in this order):
//  0. Which faces the pressure solve takes: those whose sound the step does not resolve on either
//     side (acoustic CFL >= 0.1 in both cells: the packed bed, a hot gas at a large step). The
//     others (the free surface, dust, a dilute flow) are explicit: pressure and gravity act on the
//     momentum only, as in the explicit scheme, and mass crosses them by advection alone, so the
//     yield stress that holds the momentum holds the mass too (kernels/allspeed.hpp).
//  1. A^n: the face accelerations a_f = Phi_f^g g_f - grad_f p^n, each face's impulse shared by its
//     two cells in proportion to their mass; an explicit free-surface face pushes each cell
//     against its face pressure, which is 0 at a free surface (at rest a skin's whole weight, which
//     the dense cell under it carries: kernels/allspeed.hpp).
//  2. The viscous solve on u^n + dt A^n / Phi (it sees the whole acceleration; Basilisk's centred
//     solver does the same), after which dt A^n of the pressure solve's faces is taken out again:
//     the predicted velocity u^v. Without viscosity only the explicit faces' part is added.
//  3. Pressure: the face mass flux F_f = E_f - dt grad_f p with the explicit part
//     E_f = Phi_f u^v_f + dt Phi_f^g g_f (the upwind side's MUSCL Phi; gravity only on the solve's
//     faces; a resting skin's merge into the row under it on the others) and Phi^{n+1} = Phi_eos(p^{n+1}; T, c) in every cell gives
//       Phi_eos(p_i) + sum_f w_f (p_i - p_j) = b_i,   w_f = dt^2 A_f / (V h_f),
//       b_i = Phi_i^n - (dt / V) sum_f A_f E_f,
//     a monotone concave diagonal plus a symmetric M-matrix (Casulli and Zanolli's mildly nonlinear
//     system; explicit faces couple nothing). Newton from p^n on the diagonal, each step one
//     MG-preconditioned CG solve; p >= 0 is kept by projection, and a cold cell at p = 0 with room
//     below Phi0 stays pressureless (the EOS is set-valued there: complementarity). Rows whose
//     diagonal dwarfs their couplings (those pressureless cells, and cells with T ~ 0 where dPhi/dp
//     ~ 1/T) are solved locally and taken out of the CG system, which keeps the multigrid's
//     coefficient contrast bounded.
//  4. Conservative update: Phi, Phi T, phi and the momentum by the same face fluxes F (the upwind
//     side's MUSCL T, c and velocity), the momentum plus dt A^{n+1} of the solve's faces. Phi >= 0 and Phi < Phimax hold
//     through the EOS inverse, to the Newton tolerance, for any dt (no clipping) in the solve's
//     cells; across explicit faces mass moves by advection under the CFL, and the run's bound
//     check after every step (with its retries) stands behind both.
//  5. Segregation: the Godunov segregation flux at the T of the step's start, on Phi^{n+1}, in as
//     many substeps as its own CFL needs (0 <= phi <= Phi as in the frozen-flow scene).
// Plane walls, periodic boundaries and the drum's cut cells: faces count by their open aperture,
// cells by their volume fraction (the pressure rows times it stay symmetric), the wall carries no
// flux and no impulse (it holds the material through the mass flux it stops; the viscous solve
// gives its friction), and small cells get the explicit scheme's state redistribution after the
// update. Outflow boundaries are not covered (rejected).
#include "mesh/embedded_boundary.hpp"
#include "physics/flow/allspeed_faces.hpp"
#include "physics/flow/flow_setup.hpp"
#include "physics/step_limit.hpp"
#include "solvers/cell_operator.hpp"
#include "solvers/multigrid.hpp"
#include "solvers/pcg.hpp"

namespace gf {

struct PressureStepStats {
  int newton_iterations = 0;
  int cg_iterations = 0;   // summed over the Newton iterations
  double residual = 0;     // max |mass residual| / its tolerance at the end (<= 1)
};

template <bool kSeg>
class FlowAllSpeedStep {
 public:
  // Allocates only (CUDA allows no device lambda in a constructor). eb: the drum's cut cells (empty
  // Views without a drum).
  FlowAllSpeedStep(const FlowSetup& setup, const EBGeometry& eb);

  // The stable step: CFL on |u| and on the speed the net acceleration A (from the primitives'
  // pressure) adds within the step (segregation takes substeps of its own). W: primitives with ghosts.
  // limit: the cell and the part of its rate that set the step.
  Real stable_dt(const Array4& W, StepLimit& limit) const;

  // Stages (see above). W always holds the primitives of U with ghosts filled.
  // Which faces the pressure solve takes at step dt (Mx_, My_; kernels/allspeed.hpp), from the
  // state at the step's start. The rest of the step reads them.
  void classify_faces(const Array4& W, const Array4& P, int p_component, Real dt) const;
  // a_f into Ax_, Ay_, the explicit faces' pushes into Ax_, Bx_, Ay_, By_ (after classify_faces).
  void face_accelerations(const Array4& W, const Array4& P, int p_component) const;
  // The faces' segregation speeds q_n from W's T (the step's start, as the explicit scheme's
  // hyperbolic stage sees it: the T after the viscous and conduction solve is not yet relaxed by the
  // step's heating and dissipation), or under the shear-rate law from the cells' shear rates gamma
  // (flow/shear_rate.hpp; empty under the temperature law). Without segregation: nothing.
  void segregation_speeds(const Array4& W, const Array4& gamma) const;
  // U(m) += scale A over the faces of the set (allspeed_faces.hpp).
  void add_cell_acceleration(const Array4& W, const Array4& U, Real scale, allspeed::FaceSet set) const;
  void explicit_mass_flux(const Array4& W, Real dt) const;  // E_f and b
  PressureStepStats solve_pressure(const Array4& W, Real dt);  // p^{n+1} into pressure()
  void conservative_update(const Array4& W, const Array4& U, Real dt) const;
  // 5. Segregation, after the update, in substeps of its own CFL (Phi^{n+1} frozen, the step's q_n):
  // the segregation speed S0 sqrt(T) |g| of a hot surface layer was the implicit step's limit (198/s
  // against |u|/h 67/s on the 32x32 drum). segregation_substeps: how many (0 where q_n = 0); each
  // substep the Godunov flux of the MUSCL c = phi/Phi of U (its ghosts filled) into U's phi.
  int segregation_substeps(const Array4& U, Real dt) const;
  void segregation_substep(const Array4& U, Real dt_sub) const;

  // Parts of the Newton iteration. Public only because they launch kernels (CUDA: no device lambda
  // in a private member function). Not for callers.
  struct NewtonResidual {
    double max_residual;  // max |r| / tolerance over cells not pressureless (converged: <= 1)
    double min_pressureless_Phi;  // the smallest Phi a pressureless cell is left with
  };
  NewtonResidual newton_residual(const Array4& W, Real p_scale) const;
  void assemble_newton_system() const;
  void newton_update(const Array3& dp) const;
  void fill_pressure_ghosts() const;

  // The pressure carried from step to step: the Newton solution, not the EOS of the conserved Phi
  // (whose round-off, times dp/dPhi ~ 60 in a packed bed, stirred a resting bed at 1e-12 m/s).
  // Between solves only T changes (Phi moves in the pressure step alone), so prepare_pressure adds
  // the kinetic part's change Phi G (T - T_last) to it. Unknown (at the start, after a roll-back)
  // it is the EOS of the state. Component 0 pressure, 1 the T it was made for.
  void prepare_pressure(const Array4& W) const;
  void forget_pressure() { pressure_known_ = false; }
  bool pressure_known() const { return pressure_known_; }
  void set_pressure_known() { pressure_known_ = true; }
  const Array4& pressure() const { return P_; }  // (2, nk, nj, ni): p (ghosts filled), T_last

 private:
  FlowSetup setup_;
  EBGeometry eb_;
  Array4 P_;                // pressure unknown and the T it holds (prepare_pressure)
  mutable bool pressure_known_ = false;
  Array3 Ax_, Ay_;          // face accelerations (low face of each cell); explicit faces: the left cell's push
  Array3 Bx_, By_;          // explicit faces: the right cell's push
  Array3 Mx_, My_;          // 1: face of the pressure solve; 0: explicit (momentum only)
  Array3 Qx_, Qy_;          // segregation speeds q_n of the faces (segregation_speeds)
  Array4 keep_;             // segregation substep: shares of small (0), large (1) outflow a cell can give
  Array3 Ex_, Ey_;          // explicit mass flux parts
  Array4 Gx_, Gy_;          // face fluxes of Phi, Phi T, phi, Phi u_x, Phi u_y
  Array3 b_, r_, a_, dp_;   // Newton: rhs b, residual, dPhi/dp, correction
  IArray3 local_;           // 0: row in the CG system; 1: stiff, solved locally; 2: pressureless
  Array3 x_, rhs_;          // CG correction and its right-hand side
  Real wx_ = 0, wy_ = 0;    // face couplings dt^2 / h^2 of this step
  mutable CellOperator op_;
  Multigrid mg_;
  PcgWorkspace ws_;
};

extern template class FlowAllSpeedStep<false>;
extern template class FlowAllSpeedStep<true>;

}  // namespace gf
