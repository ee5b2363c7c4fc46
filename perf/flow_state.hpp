#pragma once
// A synthetic dense-flow state for the point-physics kernels, which have no scene yet: smooth
// fields over every cell (ghosts included) that cross the yield packing Phi0 and visit heating,
// cooling and cooling-to-rest, so every branch of the closures and sources is taken somewhere.
#include "kernels/closures.hpp"
#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf::bench {

// Components of the primitive array.
enum FlowPrim : int { kPhi = 0, kUn = 1, kUt = 2, kT = 3, kC = 4, kP = 5, kFlowPrims = 6 };

// The tumbler defaults of MODEL.md section 2.
inline Material tumbler_material() {
  Material m{};
  m.Phi0 = 0.56;
  m.T0 = 0.1;
  m.eta0 = 8e-4;
  m.eps0 = 371;
  m.lambda0 = 2e-3;
  m.packing = PackingModel{};
  return m;
}

// (Phi, u_n, u_t, T, c, p) with p from the equation of state, on grid.all().
Array4 make_flow_prims(const Grid& grid, const Material& mat);

// Shear measure S2 (1/s^2) whose T_eq spans 0 .. 2e-3 m^2/s^2 around the T of make_flow_prims.
Array3 make_shear_field(const Grid& grid);

}  // namespace gf::bench
