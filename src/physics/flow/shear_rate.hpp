#pragma once
// The cells' objective shear rate gamma_dot (kernels/shear_rate.hpp) for the shear-rate segregation
// law, from the velocity gradient of the primitives W (velocity_gradient.hpp: the caller fills W's
// velocity ghosts with the viscous boundary values). Computed once per step; a face takes the smaller
// of its two cells' rates, for the segregation speed and the remixing diffusivity alike. 0 in vacuum
// and covered cells; the ghosts take the plane boundaries' images (a wall face carries neither flux).
#include "mesh/boundary.hpp"
#include "physics/flow/flow_layout.hpp"

namespace gf::flow {

// gamma(0, k, j, i) on every cell; kappa: the drum's volume fractions (empty without a drum).
void cell_shear_rates(const Grid& g, const Boundaries& bc, const Array4& W, Real Phi_vacuum, const Array3& kappa,
                      const Array4& gamma);

}  // namespace gf::flow
