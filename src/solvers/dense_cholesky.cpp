#include "solvers/dense_cholesky.hpp"

#include <string>

#include "core/errors.hpp"

namespace gf {

namespace {

using Single = Kokkos::RangePolicy<ExecSpace, Kokkos::IndexType<int>>;

// Adds -w to the (row, col) coupling of the matrix (several faces may join the same pair of cells
// on 1- or 2-cell periodic levels, hence the sum).
KOKKOS_INLINE_FUNCTION void couple(const Array1& L, const int n, const int row, const int col, const Real w) {
  if (w != 0) L(row * n + col) -= w;
}

}  // namespace

void DenseCholesky::factor(const CellOperator& op) {
  op.check();
  const Grid& g = op.grid;
  const int n = g.nx * g.ny;
  if (n > max_cells())
    throw InputError("DenseCholesky: " + std::to_string(n) + " cells, at most " + std::to_string(max_cells()));
  if (n != n_) {
    L_ = Array1("gf::dense_cholesky_L", std::size_t(n) * n);
    live_ = Array1("gf::dense_cholesky_live", n);
    work_ = Array1("gf::dense_cholesky_work", n);
    n_ = n;
  }
  op_ = op;
  const CellStencil s = op.stencil();
  const Array1 L = L_, live = live_;
  const int nx = g.nx;
  Kokkos::deep_copy(L, 0.0);
  par_for("gf::dense_cholesky_assemble", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const int row = (j - s.jl) * nx + (i - s.il);
    const auto id = [&](int jj, int ii) { return (jj - s.jl) * nx + (ii - s.il); };
    if (i > s.il) couple(L, n, row, id(j, i - 1), s.wx(k, j, i));
    else if (s.periodic_x) couple(L, n, row, id(j, s.iu - 1), s.wx(k, j, s.il));
    if (i < s.iu - 1) couple(L, n, row, id(j, i + 1), s.wx(k, j, i + 1));
    else if (s.periodic_x) couple(L, n, row, id(j, s.il), s.wx(k, j, s.il));
    if (j > s.jl) couple(L, n, row, id(j - 1, i), s.wy(k, j, i));
    else if (s.periodic_y) couple(L, n, row, id(s.ju - 1, i), s.wy(k, s.jl, i));
    if (j < s.ju - 1) couple(L, n, row, id(j + 1, i), s.wy(k, j + 1, i));
    else if (s.periodic_y) couple(L, n, row, id(s.jl, i), s.wy(k, s.jl, i));
    // A cell coupled to itself (a 1-cell periodic direction) gets -w and +w on the diagonal: no net term.
    const Real d = cell_diagonal(s, k, j, i) + L(row * n + row);
    const bool alive = d > 0;
    live(row) = alive ? Real(1) : Real(0);
    L(row * n + row) = alive ? d : Real(1);
  });
  Kokkos::parallel_for("gf::dense_cholesky_factor", Single(0, 1), KOKKOS_LAMBDA(const int) {
    for (int c = 0; c < n; ++c) {
      const Real diag0 = L(c * n + c);
      Real d = diag0;
      for (int m = 0; m < c; ++m) d -= L(c * n + m) * L(c * n + m);
      if (!(d > Real(1e-14) * diag0)) d = diag0;
      const Real lc = kmath::sqrt(d);
      L(c * n + c) = lc;
      for (int r = c + 1; r < n; ++r) {
        Real v = L(r * n + c);
        for (int m = 0; m < c; ++m) v -= L(r * n + m) * L(c * n + m);
        L(r * n + c) = v / lc;
      }
    }
  });
}

void DenseCholesky::solve(const Array3& b, const Array3& x) const {
  if (n_ == 0) throw InputError("DenseCholesky::solve before factor");
  const CellStencil s = op_.stencil();
  const Array1 L = L_, live = live_, y = work_;
  const int n = n_, nx = op_.grid.nx;
  Kokkos::parallel_for("gf::dense_cholesky_solve", Single(0, 1), KOKKOS_LAMBDA(const int) {
    const int k = 0;
    for (int r = 0; r < n; ++r) {  // L y = b
      Real v = live(r) * b(k, s.jl + r / nx, s.il + r % nx);
      for (int m = 0; m < r; ++m) v -= L(r * n + m) * y(m);
      y(r) = v / L(r * n + r);
    }
    for (int r = n - 1; r >= 0; --r) {  // L^T x = y
      Real v = y(r);
      for (int m = r + 1; m < n; ++m) v -= L(m * n + r) * y(m);
      y(r) = v / L(r * n + r);
    }
    for (int r = 0; r < n; ++r) x(k, s.jl + r / nx, s.il + r % nx) = live(r) * y(r);
  });
}

}  // namespace gf
