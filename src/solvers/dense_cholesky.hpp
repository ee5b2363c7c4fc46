#pragma once
// Exact solve of a small CellOperator (the multigrid's coarsest level) by a dense Cholesky factor.
// Small grids are dominated by kernel-launch latency, not arithmetic: an iterative coarsest solve
// cost hundreds of launches per V-cycle (CG to 1e-12 on a near-rigid 3x3 drum level), while this is
// one launch to factor per setup and one per solve. The factor and solve run as single-thread device
// kernels (n <= a few hundred cells), so the data never leaves the execution space.
#include "solvers/cell_operator.hpp"

namespace gf {

class DenseCholesky {
 public:
  // Assembles and factors op's matrix (n = nx * ny <= max_cells()). Rows without any mass or
  // coupling (dead cells) become identity rows whose solution is 0, as the smoother leaves them.
  // A pivot that rounding drives to (or below) 1e-14 of its diagonal is replaced by that diagonal:
  // the result stays an SPD preconditioner even for a singular (pure-Neumann, massless) operator.
  void factor(const CellOperator& op);
  // x = A^-1 b on op's interior cells.
  void solve(const Array3& b, const Array3& x) const;

  int size() const { return n_; }
  static int max_cells() { return 1024; }  // 8 MB of factor: beyond that, iterate

 private:
  CellOperator op_;
  int n_ = 0;
  Array1 L_;     // n x n, row-major; the lower triangle holds the factor
  Array1 live_;  // 1 for rows of live cells, 0 for dead ones
  Array1 work_;  // n: right-hand side, then solution
};

}  // namespace gf
