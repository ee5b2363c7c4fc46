#pragma once
// Uniform Cartesian grid: interior cells plus ng ghost layers in each active direction.
// 2D runs have nz = 1 and no ghosts in k, so every array and loop already carries k for 3D.
#include "kernels/types.hpp"

namespace gf {

struct Grid {
  int nx = 1, ny = 1, nz = 1;  // interior cells
  int ng = 2;                  // ghost layers in x, y (and z when nz > 1)
  Real x0 = 0, y0 = 0, z0 = 0; // lower corner of the interior
  Real dx = 1, dy = 1, dz = 1;

  KOKKOS_INLINE_FUNCTION int ngz() const { return nz > 1 ? ng : 0; }
  KOKKOS_INLINE_FUNCTION int ni() const { return nx + 2 * ng; }
  KOKKOS_INLINE_FUNCTION int nj() const { return ny + 2 * ng; }
  KOKKOS_INLINE_FUNCTION int nk() const { return nz + 2 * ngz(); }
  int dim() const { return nz > 1 ? 3 : 2; }
  long long cells() const { return (long long)nx * ny * nz; }

  // Cell-centre coordinates of array index i, j, k (ghosts included: index ng is the first interior).
  KOKKOS_INLINE_FUNCTION Real xc(int i) const { return x0 + (i - ng + Real(0.5)) * dx; }
  KOKKOS_INLINE_FUNCTION Real yc(int j) const { return y0 + (j - ng + Real(0.5)) * dy; }
  KOKKOS_INLINE_FUNCTION Real zc(int k) const { return z0 + (k - ngz() + Real(0.5)) * dz; }
  // 2D cells have unit depth: volumes are areas and totals are per metre of depth.
  KOKKOS_INLINE_FUNCTION Real cell_volume() const { return nz > 1 ? dx * dy * dz : dx * dy; }

  Box interior() const { return {ngz(), ngz() + nz, ng, ng + ny, ng, ng + nx}; }
  Box all() const { return {0, nk(), 0, nj(), 0, ni()}; }
};

}  // namespace gf
