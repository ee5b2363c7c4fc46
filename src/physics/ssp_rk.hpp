#pragma once
// Strong-stability-preserving Runge-Kutta stages (Shu-Osher form): every stage is a convex
// combination of forward-Euler steps, so bounds that forward Euler keeps under the CFL limit hold.
#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf {

// U <- a * U0 + b * (U + dt * dUdt) on the interior, for all nvar components.
inline void rk_combine(const Grid& grid, int nvar, Real a, Real b, Real dt, const Array4& U, const Array4& U0,
                       const Array4& dUdt) {
  par_for("rk_combine", grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    for (int v = 0; v < nvar; ++v) U(v, k, j, i) = a * U0(v, k, j, i) + b * (U(v, k, j, i) + dt * dUdt(v, k, j, i));
  });
}

// SSP-RK2 (Heun): U1 = U + dt L(U);  U = U0/2 + (U1 + dt L(U1))/2.
// L(U, dUdt) evaluates the right-hand side from a ghost-filled U; fill(U) fills ghosts.
template <class Rhs, class Fill>
void ssp_rk2(const Grid& grid, int nvar, Real dt, const Array4& U, const Array4& U0, const Array4& dUdt,
             const Rhs& L, const Fill& fill) {
  Kokkos::deep_copy(U0, U);
  L(U, dUdt);
  rk_combine(grid, nvar, 0, 1, dt, U, U0, dUdt);
  fill(U);
  L(U, dUdt);
  rk_combine(grid, nvar, 0.5, 0.5, dt, U, U0, dUdt);
  fill(U);
}

}  // namespace gf
