#pragma once
// Device-side view of the cell-centred operator (A u)_c = a_c u_c + sum_f w_f (u_c - u_nb(f)):
// only Views and ints, so kernels capture it by value.
#include "kernels/types.hpp"

namespace gf {

// Face convention: wx(k, j, i) couples cells i-1 and i, wy(k, j, i) couples j-1 and j.
// Non-periodic boundary faces are never read (a Dirichlet wall lives in a). In a periodic direction
// the wrap-around face is the first one (index il resp. jl); the last face is never read, so the
// operator stays symmetric whatever the caller stored there.
struct CellStencil {
  Array3 a, wx, wy;
  int il, iu, jl, ju;  // interior [il, iu) x [jl, ju)
  int periodic_x, periodic_y;
};

// Sum of the face conductances of cell (k, j, i) and sum of w_f * x(neighbour across f).
KOKKOS_INLINE_FUNCTION void cell_couplings(const CellStencil& s, const Array3& x, const int k, const int j,
                                           const int i, Real& wsum, Real& wx_nb) {
  wsum = 0;
  wx_nb = 0;
  if (i > s.il) {
    const Real w = s.wx(k, j, i);
    wsum += w;
    wx_nb += w * x(k, j, i - 1);
  } else if (s.periodic_x) {
    const Real w = s.wx(k, j, s.il);
    wsum += w;
    wx_nb += w * x(k, j, s.iu - 1);
  }
  if (i < s.iu - 1) {
    const Real w = s.wx(k, j, i + 1);
    wsum += w;
    wx_nb += w * x(k, j, i + 1);
  } else if (s.periodic_x) {
    const Real w = s.wx(k, j, s.il);
    wsum += w;
    wx_nb += w * x(k, j, s.il);
  }
  if (j > s.jl) {
    const Real w = s.wy(k, j, i);
    wsum += w;
    wx_nb += w * x(k, j - 1, i);
  } else if (s.periodic_y) {
    const Real w = s.wy(k, s.jl, i);
    wsum += w;
    wx_nb += w * x(k, s.ju - 1, i);
  }
  if (j < s.ju - 1) {
    const Real w = s.wy(k, j + 1, i);
    wsum += w;
    wx_nb += w * x(k, j + 1, i);
  } else if (s.periodic_y) {
    const Real w = s.wy(k, s.jl, i);
    wsum += w;
    wx_nb += w * x(k, s.jl, i);
  }
}

// Diagonal a_c + sum_f w_f of cell (k, j, i).
KOKKOS_INLINE_FUNCTION Real cell_diagonal(const CellStencil& s, const int k, const int j, const int i) {
  Real wsum, unused;
  cell_couplings(s, s.a, k, j, i, wsum, unused);
  return s.a(k, j, i) + wsum;
}

}  // namespace gf
