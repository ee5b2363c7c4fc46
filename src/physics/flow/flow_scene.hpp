#pragma once
// The hybrid kinetic-theory / soil-mechanics flow (MODEL.md sections 1, 3, 4) on a Cartesian grid:
// explicit well-balanced HLLC for advection, pressure and gravity (SSP-RK2); the stiff local
// T source updated exactly; viscous stress and heat conduction implicit (MG-preconditioned CG).
// Segregation of the small particles is compiled in only when kSeg is true.
#include <functional>
#include <memory>

#include "mesh/embedded_boundary.hpp"
#include "mesh/state_redistribution.hpp"
#include "physics/flow/flow_hyperbolic.hpp"
#include "physics/flow/flow_layout.hpp"
#include "physics/flow/flow_setup.hpp"
#include "physics/scene.hpp"

namespace gf {

class FlowViscousSolver;
class FlowRemixing;
template <bool kSeg>
class FlowAllSpeedStep;

// Per-step solver numbers (for history.csv).
struct FlowStepStats {
  int viscous_iterations = 0, conduction_iterations = 0;
  double viscous_residual = 0, conduction_residual = 0;
  int pressure_newton_iterations = 0, pressure_cg_iterations = 0;  // implicit pressure only
  double pressure_residual = 0;
  int segregation_substeps = 0;  // implicit pressure with segregation only
  int remixing_substeps = 0;     // with segregation.remixing only
};

template <bool kSeg>
class FlowScene final : public Scene {
 public:
  static constexpr int NV = flow::num_conserved<kSeg>();

  explicit FlowScene(const FlowSetup& setup);
  ~FlowScene() override;

  // Sets U from primitives given on the interior: W(0..4) = Phi, u_x, u_y, T, c.
  void set_primitives(const Array4& W);

  Real stable_dt() const override;
  StepLimit step_limit() const override { return limit_; }
  void advance(Real dt) override;
  Diagnostics diagnostics() const override;
  std::vector<io::FieldData> output_fields() const override;
  std::vector<std::string> extra_columns() const override;
  std::vector<double> extra_values() const override;
  double segregation_index() const;  // 0 mixed .. 1 fully segregated (segregation scenes)
  std::optional<ErrorNorms> error_vs_exact() const override;
  // Phi in [0, Phimax(c)), T >= 0 and 0 <= phi <= Phi, to round-off; names the first bad cell.
  std::optional<std::string> check_state() const override;
  void refresh_ghosts() override;
  // The implicit rates of the last two steps behind the viscous solves' initial guesses.
  SolverMemory solver_memory() const override;
  void restore_solver_memory(const SolverMemory& memory) override;

  // A case with an exact solution installs how to measure the error of this scene against it.
  void set_exact_error(std::function<ErrorNorms(const FlowScene&)> f) { exact_error_ = std::move(f); }

  const FlowSetup& setup() const { return setup_; }
  const Array4& primitives() const { return W_; }  // valid after update_primitives()
  void update_primitives() const;
  const FlowStepStats& last_stats() const { return stats_; }
  // Max over interior (uncovered) cells of |u| (m/s).
  Real max_speed() const;
  // The drum's cut-cell geometry (empty Views without a drum).
  const EBGeometry& geometry() const { return eb_; }

  // The steps of advance(). Public only because they launch kernels: CUDA rejects a device lambda
  // in a private or protected member function (docs/portability.md). Not for callers.
  void fill(const Array4& U) const;
  void rhs(const Array4& U, const Array4& dUdt) const;
  void local_sources(Real dt);
  void rhs_embedded(const Array4& dUdt) const;
  flow::FlowFaceFlux<kSeg> face_flux() const;  // the face-flux functor over the current primitives
  void set_covered_primitives() const;  // covered cells: wall velocity, no material
  void clamp_small_in_vacuum(const Array4& U) const;  // phi into [0, Phi] where Phi < Phi_vacuum
  void advance_hyperbolic(Real dt);         // explicit pressure: HLLC, SSP-RK2
  void advance_implicit_pressure(Real dt);  // implicit pressure: flow_allspeed.hpp (with the viscous solve)
  // The cells' shear rates of the current state into shear_rate() (flow/shear_rate.hpp; the shear-
  // rate segregation law only): the segregation speeds and the remixing of the step read them.
  void compute_shear_rates() const;
  const Array4& shear_rate() const { return gamma_; }  // empty under the temperature law
  bool shear_law() const { return kSeg && setup_.segregation_law == SegregationLaw::ShearRate; }

 private:
  FlowSetup setup_;
  MirrorParity parity_;
  Array4 U0_, dUdt_;
  FaceFluxArrays face_flux_;  // each open face's flux and its two hydrostatic corrections
  mutable Array4 W_;
  Array4 gamma_;  // the cells' shear rates (shear-rate law only)
  std::unique_ptr<FlowViscousSolver> viscous_;
  std::unique_ptr<FlowAllSpeedStep<kSeg>> allspeed_;  // with setup.implicit_pressure
  std::unique_ptr<FlowRemixing> remixing_;            // with segregation and remixing_length or remixing_area > 0
  EBGeometry eb_;
  std::unique_ptr<StateRedistribution> srd_;
  FlowStepStats stats_;
  mutable StepLimit limit_;  // what set the last stable_dt()
  std::function<ErrorNorms(const FlowScene&)> exact_error_;
};

extern template class FlowScene<false>;
extern template class FlowScene<true>;

}  // namespace gf
