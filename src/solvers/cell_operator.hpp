#pragma once
// The one SPD cell-centred operator every implicit diffusion step maps onto:
//   (A u)_c = a_c u_c + sum over faces f of w_f (u_c - u_nb(f)).
// a >= 0: mass term (Phi V / dt) plus any Dirichlet-wall conductance (the wall value goes to the rhs);
// w >= 0: face conductances, 0 = no coupling (Neumann wall, covered cell). Covered cells: a = 1,
// all w = 0 (identity rows). Fields carry the grid's ghost layers; only interior cells are touched.
#include "mesh/grid.hpp"
#include "solvers/cell_stencil.hpp"

namespace gf {

struct CellOperator {
  Grid grid;
  Array3 a;   // (nk, nj, ni)
  Array3 wx;  // (nk, nj, ni + 1): face i couples cells i-1 and i
  Array3 wy;  // (nk, nj + 1, ni): face j couples cells j-1 and j
  // Optional (may be left empty): the part of a that is Dirichlet-wall conductance, 0 <= a_wall <= a.
  // A is the same with or without it; multigrid uses it to coarsen walls correctly (a wall's
  // conductance halves with distance, a mass term just adds up).
  Array3 a_wall;
  bool periodic_x = false, periodic_y = false;

  // Zero-filled coefficient arrays for grid g (2D only: nz = 1).
  static CellOperator zeros(const Grid& g, bool periodic_x, bool periodic_y);

  // Throws InputError when the extents do not match the grid or the grid is 3D.
  void check() const;
  CellStencil stencil() const;

  void apply(const Array3& x, const Array3& y) const;                       // y = A x
  void residual(const Array3& b, const Array3& x, const Array3& r) const;  // r = b - A x
  void diagonal(const Array3& d) const;                                     // d = a + sum_f w_f
};

}  // namespace gf
