#pragma once
// The advection scene's face flux: MUSCL reconstruction of Phi and phi, upwinded with the prescribed
// uniform velocity. A functor, so the scene and perf/'s loop-pattern study drive the same physics.
#include "kernels/advection.hpp"
#include "physics/flux_divergence.hpp"

namespace gf {

struct AdvectionFaceFlux {
  Array4 U;
  Real u0, u1;
  Limiter lim;
  KOKKOS_INLINE_FUNCTION FluxVec<2> operator()(const int d, const int k, const int j, const int i) const {
    const Real un = d == 0 ? u0 : (d == 1 ? u1 : Real(0));
    FluxVec<2> f;
    for (int v = 0; v < 2; ++v) {
      int k0 = k, j0 = j, i0 = i, k1 = k, j1 = j, i1 = i, k2 = k, j2 = j, i2 = i, k3 = k, j3 = j, i3 = i;
      step_along(d, -2, k0, j0, i0);
      step_along(d, -1, k1, j1, i1);
      step_along(d, 1, k3, j3, i3);
      const FaceStates q = muscl_face(U(v, k0, j0, i0), U(v, k1, j1, i1), U(v, k2, j2, i2), U(v, k3, j3, i3), lim);
      f.v[v] = upwind_flux(q, un);
    }
    return f;
  }
};

}  // namespace gf
