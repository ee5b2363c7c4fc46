#pragma once
// The one face loop. A face-flux functor gives the flux of all NV components through the low face
// of cell (k, j, i) in direction d (face i-1/2 for d = 0), as seen by the cell on its right
// (for_right = true) or on its left: well-balanced schemes add a cell-side correction there, a plain
// conservative flux ignores the flag. This turns it into
//   dUdt(v, k, j, i) = -sum_d (F_d(i+1/2) - F_d(i-1/2)) / h_d
// The loop pattern (fused per cell: each face evaluated twice, no flux arrays) is chosen here, once;
// perf/ benchmarks it against the split pattern.
#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf {

template <int NV>
struct FluxVec {
  Real v[NV];
};

template <int NV, class FaceFlux>
void flux_divergence(const char* label, const Grid& grid, const FaceFlux& face_flux, const Array4& dUdt) {
  const Real inv_h[3] = {1 / grid.dx, 1 / grid.dy, 1 / grid.dz};
  const Real ihx = inv_h[0], ihy = inv_h[1], ihz = inv_h[2];
  const bool three_d = grid.nz > 1;
  par_for(label, grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real acc[NV];
    FluxVec<NV> lo = face_flux(0, k, j, i, true), hi = face_flux(0, k, j, i + 1, false);
    for (int v = 0; v < NV; ++v) acc[v] = (lo.v[v] - hi.v[v]) * ihx;
    lo = face_flux(1, k, j, i, true);
    hi = face_flux(1, k, j + 1, i, false);
    for (int v = 0; v < NV; ++v) acc[v] += (lo.v[v] - hi.v[v]) * ihy;
    if (three_d) {
      lo = face_flux(2, k, j, i, true);
      hi = face_flux(2, k + 1, j, i, false);
      for (int v = 0; v < NV; ++v) acc[v] += (lo.v[v] - hi.v[v]) * ihz;
    }
    for (int v = 0; v < NV; ++v) dUdt(v, k, j, i) = acc[v];
  });
}

// Offsets of the cell m steps along direction d from (k, j, i).
KOKKOS_INLINE_FUNCTION void step_along(int d, int m, int& k, int& j, int& i) {
  if (d == 0) i += m;
  else if (d == 1) j += m;
  else k += m;
}

}  // namespace gf
