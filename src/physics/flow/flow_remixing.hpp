#pragma once
// Diffusive remixing of the small particles (segregation.remixing) as a split step after the flow
// update of each step, for both pressure schemes: explicit substeps of
//   d_t phi = div(D Phi_f grad c),   D = L_D sqrt(T_f)  or, under the shear-rate law,
//   D = C_D dbar^2 gamma_dot_f (the step's shear rates, flow/shear_rate.hpp; kernels/segregation.hpp)
// on the step's end Phi and T, which the substeps do not change. Each substep is then a convex
// combination of c values (D dt_sub sum_d 2 / (kappa h_d^2) <= cfl <= 1), so 0 <= phi <= Phi holds
// by construction, and the face fluxes telescope: the small mass is conserved to round-off. Faces
// with a cell below half a volume (drum cut cells) or below Phi_vacuum carry no remixing.
#include "mesh/embedded_boundary.hpp"
#include "physics/flow/flow_setup.hpp"

namespace gf {

class FlowRemixing {
 public:
  FlowRemixing(const FlowSetup& setup, const EBGeometry& eb);
  // Substeps that the CFL number asks for a step of dt on U (ghosts filled); 0 where nothing mixes.
  // gamma: the cells' shear rates under the shear-rate law, else empty.
  int substeps(const Array4& U, Real dt, const Array4& gamma) const;
  // One substep of dt_sub on U's small-particle component (reads the ghosts; the caller refills them).
  void substep(const Array4& U, Real dt_sub, const Array4& gamma) const;
  bool shear_law() const { return setup_.segregation_law == SegregationLaw::ShearRate; }
  Real scale() const { return shear_law() ? setup_.remixing_area : setup_.remixing_length; }

 private:
  FlowSetup setup_;
  EBGeometry eb_;
  Array3 Fx_, Fy_;  // the faces' remixing fluxes of phi
};

}  // namespace gf
