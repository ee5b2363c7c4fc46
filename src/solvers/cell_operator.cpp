#include "solvers/cell_operator.hpp"

#include <string>

#include "core/errors.hpp"

namespace gf {

namespace {

bool has_extents(const Array3& v, int n0, int n1, int n2) {
  return v.extent_int(0) == n0 && v.extent_int(1) == n1 && v.extent_int(2) == n2;
}

std::string extents_text(const Array3& v) {
  return "(" + std::to_string(v.extent(0)) + ", " + std::to_string(v.extent(1)) + ", " +
         std::to_string(v.extent(2)) + ")";
}

}  // namespace

CellOperator CellOperator::zeros(const Grid& g, bool periodic_x, bool periodic_y) {
  CellOperator op;
  op.grid = g;
  op.periodic_x = periodic_x;
  op.periodic_y = periodic_y;
  op.a = Array3("gf::cell_operator_a", g.nk(), g.nj(), g.ni());
  op.wx = Array3("gf::cell_operator_wx", g.nk(), g.nj(), g.ni() + 1);
  op.wy = Array3("gf::cell_operator_wy", g.nk(), g.nj() + 1, g.ni());
  op.check();
  return op;
}

void CellOperator::check() const {
  if (grid.nz != 1) {
    throw InputError("CellOperator: only 2D grids (nz = 1) are supported, got nz = " + std::to_string(grid.nz) +
                     "; 3D needs z faces");
  }
  if (grid.nx < 1 || grid.ny < 1) throw InputError("CellOperator: empty grid");
  const int nk = grid.nk(), nj = grid.nj(), ni = grid.ni();
  if (!has_extents(a, nk, nj, ni)) throw InputError("CellOperator: a has extents " + extents_text(a));
  if (!has_extents(wx, nk, nj, ni + 1)) throw InputError("CellOperator: wx has extents " + extents_text(wx));
  if (!has_extents(wy, nk, nj + 1, ni)) throw InputError("CellOperator: wy has extents " + extents_text(wy));
  if (a_wall.data() != nullptr && !has_extents(a_wall, nk, nj, ni)) {
    throw InputError("CellOperator: a_wall has extents " + extents_text(a_wall));
  }
}

CellStencil CellOperator::stencil() const {
  const Box b = grid.interior();
  return {a, wx, wy, b.il, b.iu, b.jl, b.ju, periodic_x ? 1 : 0, periodic_y ? 1 : 0};
}

void CellOperator::apply(const Array3& x, const Array3& y) const {
  const CellStencil s = stencil();
  par_for("gf::cell_operator_apply", grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real wsum, wx_nb;
    cell_couplings(s, x, k, j, i, wsum, wx_nb);
    y(k, j, i) = (s.a(k, j, i) + wsum) * x(k, j, i) - wx_nb;
  });
}

void CellOperator::residual(const Array3& b, const Array3& x, const Array3& r) const {
  const CellStencil s = stencil();
  par_for("gf::cell_operator_residual", grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real wsum, wx_nb;
    cell_couplings(s, x, k, j, i, wsum, wx_nb);
    r(k, j, i) = b(k, j, i) - ((s.a(k, j, i) + wsum) * x(k, j, i) - wx_nb);
  });
}

void CellOperator::diagonal(const Array3& d) const {
  const CellStencil s = stencil();
  par_for("gf::cell_operator_diagonal", grid.interior(),
          KOKKOS_LAMBDA(const int k, const int j, const int i) { d(k, j, i) = cell_diagonal(s, k, j, i); });
}

}  // namespace gf
