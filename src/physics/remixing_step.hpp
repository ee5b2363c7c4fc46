#pragma once
// Implicit diffusive remixing (Gray & Chugunov) with Phi frozen: one backward-Euler step of
//   d_t (Phi c) = div(D Phi grad c)
// written symmetric in c, (Phi V/dt) c_new - D div(Phi_f grad c_new) = (Phi V/dt) c*, i.e. the
// CellOperator with a = Phi V/dt and w_f = D Phi_f A_f / h (Phi_f = min of the two cells; wall faces
// carry nothing). It is an M-matrix, so c_new stays in [0, 1]. phi is then updated in flux form,
// phi += dt/V sum_f w_f (c_nb - c), with the solved c: the face fluxes telescope, so the small-
// particle mass is conserved to round-off however loosely the solver converged.
#include "mesh/boundary.hpp"
#include "solvers/multigrid.hpp"

namespace gf {

class RemixingStep {
 public:
  // Phi: the frozen packing with filled ghosts (extents of grid). Vacuum cells (Phi = 0) are
  // decoupled rows of the operator and keep phi = 0.
  RemixingStep(const Grid& grid, const Boundaries& bc, const Array3& Phi, Real diffusivity,
               const SolveControls& controls);

  // One step of size dt on component v of U (interior cells; the caller refills ghosts).
  // Throws NumericalError if the solver does not converge.
  void apply(const Array4& U, int v, Real dt);
  const SolveStats& last_stats() const { return stats_; }

 private:
  Grid grid_;
  Array3 Phi_;
  CellOperator op_;
  Multigrid mg_;
  PcgWorkspace ws_;
  Array3 b_, c_;
  SolveControls controls_;
  SolveStats stats_;
  Real setup_dt_ = -1;
};

}  // namespace gf
