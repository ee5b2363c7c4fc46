#include "physics/flow/shear_rate.hpp"

#include "kernels/shear_rate.hpp"
#include "physics/flow/velocity_gradient.hpp"

namespace gf::flow {

void cell_shear_rates(const Grid& g, const Boundaries& bc, const Array4& W, const Real Phi_vacuum,
                      const Array3& kappa, const Array4& gamma) {
  const bool eb = kappa.extent(0) > 0;
  par_for("flow_cell_shear_rate", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if ((eb && kappa(k, j, i) <= 0) || !(W(wPhi, k, j, i) > Phi_vacuum)) {
      gamma(0, k, j, i) = 0;
      return;
    }
    const VelocityGradient du = velocity_gradient(W, g, k, j, i, Phi_vacuum, kappa);
    gamma(0, k, j, i) = deviatoric_shear_rate(du.uxx, du.uxy, du.uyx, du.uyy);
  });
  MirrorParity even;  // a scalar: no sign flips at a mirror wall
  even.nvar = 1;
  for (auto& d : even.sign) d[0] = 1;
  fill_ghosts(g, bc, even, gamma);
}

}  // namespace gf::flow
