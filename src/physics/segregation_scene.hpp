#pragma once
// Size segregation with the flow frozen (MODEL.md sections 1, 4, 5.5, 5.6): Phi(x), T(x) and a
// uniform u are prescribed once; only the small-particle fraction phi evolves,
//   d_t phi + div(phi u) = -div(J),  J = S0 sqrt(T) g phi (Phi - phi) / Phi,
// optionally with implicit diffusive remixing D div(Phi grad c). MUSCL on c = phi/Phi, the exact
// Godunov flux of the segregation quadratic plus the prescribed mass flux times the upwind c, SSP-RK2.
// Walls carry no flux of phi. No flow kernel runs. 0 <= phi <= Phi holds at every stage under the
// CFL limit (monotone in c, Phi_f = min of the two cells, c = 0 and c = 1 carry no segregation flux).
#include <functional>
#include <memory>

#include "kernels/reconstruct.hpp"
#include "mesh/boundary.hpp"
#include "physics/flux_divergence.hpp"
#include "physics/remixing_step.hpp"
#include "physics/scene.hpp"

namespace gf {

using PointField = std::function<Real(Real x, Real y)>;
using PointFieldInTime = std::function<Real(Real x, Real y, Real t)>;

struct SegregationSetup {
  Grid grid;
  Boundaries bc;            // periodic or wall on each side (2D)
  Real S0 = 1.5;            // segregation constant [s^2/m]
  Real gx = 0, gy = -9.81;  // gravity [m/s^2]
  Real ux = 0, uy = 0;      // prescribed uniform velocity; Phi u must be divergence-free on the grid
  Real cfl = 0.4;           // of max |u_d| + |q_d| per direction; bounds need cfl <= 1/2
  Limiter limiter = Limiter::MC;
  PointField Phi = [](Real, Real) { return Real(0.6); };  // sampled at cell centres, in [0, 1)
  PointField T = [](Real, Real) { return Real(4.6182e-3); };
  PointField c_initial = [](Real, Real) { return Real(0.5); };  // averaged over each cell
  PointFieldInTime c_exact;  // optional: the error_vs_exact reference (averaged over each cell)
  int subsamples = 16;       // per direction, for the cell averages of c_initial and c_exact
  // optional, preferred over c_exact: the exact average over the cell [x0, x1] x [y0, y1] at t
  // (sampling a piecewise-constant reference puts an O(h / subsamples) error into the reference itself)
  std::function<Real(Real x0, Real x1, Real y0, Real y1, Real t)> c_exact_cell;
  Real diffusivity = 0;      // D of remixing [m^2/s]; 0: off
  SolveControls remixing_solve{1e-10, 0, 200};
};

class SegregationScene final : public Scene {
 public:
  explicit SegregationScene(const SegregationSetup& setup);  // InputError on inconsistent setups
  Real stable_dt() const override;
  void advance(Real dt) override;
  Diagnostics diagnostics() const override;
  std::vector<io::FieldData> output_fields() const override;
  std::vector<std::string> extra_columns() const override;
  std::vector<double> extra_values() const override;
  std::optional<ErrorNorms> error_vs_exact() const override;  // of c, over cells with Phi > 0

  // Host copies of the interior (k, j, i): the prescribed Phi and the current c (0 in vacuum).
  std::vector<double> Phi_host() const;
  std::vector<double> c_host() const;
  // Cell averages of f(x, y) (m x m midpoint samples per cell), interior cells, host (k, j, i).
  std::vector<double> cell_averages(const PointField& f) const;

  // Public only because they launch kernels: CUDA rejects a device lambda in a private or
  // protected member function (docs/portability.md). Not for callers.
  void rhs(const Array4& U, const Array4& dUdt) const;
  void check_mass_flux_divergence_free() const;

 private:
  SegregationSetup setup_;
  MirrorParity parity_;
  Array3 Phi_, T_, c_;
  Array4 U0_, dUdt_;
  FaceFluxArrays face_flux_;
  Real max_q_[2] = {0, 0};  // largest |S0 sqrt(T) g_d| over the grid
  std::unique_ptr<RemixingStep> remixing_;
};

}  // namespace gf
