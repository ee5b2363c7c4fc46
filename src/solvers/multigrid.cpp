#include "solvers/multigrid.hpp"

#include <algorithm>
#include <string>

#include "core/errors.hpp"

namespace gf {

namespace {

// Operator-dependent interpolation, one direction at a time. Fine cell f takes its parent's value and
// the value of the coarse cell q on its outer side, weighted by the conductances of the paths to the
// two coarse centres: to the parent, half the face inside the parent (g_in = 2 w_in); to q, the face
// between them in series with half the face inside q. Constant coefficients give 3/4, 1/4 (bilinear);
// across a 1e8 jump or a wall (w = 0) the weight goes to the side f is coupled to.

// Face value of a face line: x faces wx(k, line, f) or y faces wy(k, f, line), f an interior face index.
KOKKOS_INLINE_FUNCTION Real face_value(const Array3& w, const int xdir, const int k, const int line, const int f,
                                       const int ng) {
  return xdir ? w(k, line, f + ng) : w(k, f + ng, line);
}

KOKKOS_INLINE_FUNCTION int wrap(const int f, const int n) { return f < 0 ? f + n : (f >= n ? f - n : f); }

// Outer coarse neighbour q of fine index f (parent f / 2) in a direction of nc coarse cells; the
// parent itself where there is none (its weight is then 0).
KOKKOS_INLINE_FUNCTION int outer_coarse(const int f, const int nc, const int periodic) {
  const int parent = f / 2, q = f % 2 == 0 ? parent - 1 : parent + 1;
  if (q >= 0 && q < nc) return q;
  return periodic ? wrap(q, nc) : parent;
}

// Weight of q in fine cell f's interpolation (the parent gets 1 minus it).
KOKKOS_INLINE_FUNCTION Real outer_weight(const Array3& w, const int xdir, const int k, const int line, const int f,
                                         const int nf, const int nc, const int periodic, const int ng) {
  const int even = f % 2 == 0;
  const Real w_in = face_value(w, xdir, k, line, f | 1, ng);
  Real g_out = 0;
  if (outer_coarse(f, nc, periodic) != f / 2) {
    const int across = even ? f : f + 1;    // face between f and q
    const int inside = even ? f - 1 : f + 2;  // face inside q (2 q + 1)
    const Real w1 = face_value(w, xdir, k, line, periodic ? wrap(across, nf) : across, ng);
    const Real w2 = face_value(w, xdir, k, line, periodic ? wrap(inside, nf) : inside, ng);
    // w2 = 0: q's fine cell next to f is all of q in this direction, so q's centre sits on it.
    g_out = w1 > 0 ? (w2 > 0 ? Real(1) / (Real(1) / w1 + Real(0.5) / w2) : w1) : Real(0);
  }
  // w_in = 0 (sibling covered): f is all of its parent in this direction, so the parent's value is
  // f's own (injection). Weighting q alone there left the parent's wall and mass, which the coarse
  // operator lumps into the parent, without any fine cell to act on: the drum's V-cycle diverged.
  const Real g_in = 2 * w_in, g = g_in + g_out;
  return (w_in > 0 && g > 0) ? g_out / g : Real(0);
}

struct LevelShape {
  int nx, ny, ng;
  int periodic_x, periodic_y;
};

LevelShape shape_of(const CellOperator& op) {
  return {op.grid.nx, op.grid.ny, op.grid.ng, op.periodic_x ? 1 : 0, op.periodic_y ? 1 : 0};
}

// Coarse coefficients from the fine ones.
// - Face conductance: 1/2 the sum of the 2 fine faces on the coarse face (exact for constant
//   coefficients; a series/harmonic rule weakens near-rigid regions and made the V-cycle diverge
//   at 1e8 jumps).
// - Mass adds up. A wall seen from the coarse centre is half a fine cell further away: its
//   conductance goes in series with the path through the cell's two faces inside the coarse cell;
//   when one of those is cut (wall, covered sibling) the centre is no further and it just adds up.
// - Fine cells without any coupling (covered cells, vacuum with zero conductance) are solved
//   exactly by the smoother and add nothing.
void build_coarse_operator(const CellOperator& fine, const CellOperator& coarse) {
  const CellStencil fs = fine.stencil();
  const LevelShape f = shape_of(fine);
  const int nxc = coarse.grid.nx, nyc = coarse.grid.ny, ngc = coarse.grid.ng;
  const Array3 ac = coarse.a, awc = coarse.a_wall, wxc = coarse.wx, wyc = coarse.wy;
  const Array3 fa = fine.a, faw = fine.a_wall, fwx = fine.wx, fwy = fine.wy;
  const int has_wall = fine.a_wall.data() != nullptr ? 1 : 0;

  par_for("gf::mg_coarse_mass", coarse.grid.interior(), KOKKOS_LAMBDA(const int k, const int J, const int I) {
    Real mass = 0, wall = 0;
    const int jm = 2 * (J - ngc) + 1 + f.ng, im = 2 * (I - ngc) + 1 + f.ng;  // inner faces of the 2x2 block
    for (int dj = 0; dj < 2; ++dj) {
      for (int di = 0; di < 2; ++di) {
        const int j = jm - 1 + dj, i = im - 1 + di;
        if (!(cell_diagonal(fs, k, j, i) > fa(k, j, i))) continue;  // isolated cell
        const Real aw = has_wall ? clamp(faw(k, j, i), 0, fa(k, j, i)) : Real(0);
        mass += fa(k, j, i) - aw;
        if (aw > 0) {
          const Real gx = fwx(k, j, im), gy = fwy(k, jm, i);
          wall += (gx > 0 && gy > 0) ? Real(1) / (Real(1) / (gx + gy) + Real(1) / aw) : aw;
        }
      }
    }
    ac(k, J, I) = mass + wall;
    awc(k, J, I) = wall;
  });

  const Box xfaces{0, coarse.grid.nk(), ngc, ngc + nyc, ngc, ngc + nxc + 1};
  par_for("gf::mg_coarse_wx", xfaces, KOKKOS_LAMBDA(const int k, const int J, const int I) {
    int fc = I - ngc;  // coarse face index in [0, nxc]
    if (!f.periodic_x && (fc == 0 || fc == nxc)) {
      wxc(k, J, I) = 0;
      return;
    }
    if (fc == nxc) fc = 0;
    const int i = 2 * fc + f.ng, j = 2 * (J - ngc) + f.ng;
    wxc(k, J, I) = Real(0.5) * (fwx(k, j, i) + fwx(k, j + 1, i));
  });

  const Box yfaces{0, coarse.grid.nk(), ngc, ngc + nyc + 1, ngc, ngc + nxc};
  par_for("gf::mg_coarse_wy", yfaces, KOKKOS_LAMBDA(const int k, const int J, const int I) {
    int fc = J - ngc;
    if (!f.periodic_y && (fc == 0 || fc == nyc)) {
      wyc(k, J, I) = 0;
      return;
    }
    if (fc == nyc) fc = 0;
    const int j = 2 * fc + f.ng, i = 2 * (I - ngc) + f.ng;
    wyc(k, J, I) = Real(0.5) * (fwy(k, j, i) + fwy(k, j, i + 1));
  });
}

void compute_inverse_diagonal(const CellOperator& op, const Array3& inv_diag) {
  const CellStencil s = op.stencil();
  par_for("gf::mg_inverse_diagonal", op.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real d = cell_diagonal(s, k, j, i);
    inv_diag(k, j, i) = d > 0 ? Real(1) / d : Real(0);
  });
}

int count_bad_diagonals(const CellOperator& op) {
  const CellStencil s = op.stencil();
  int bad = 0;
  par_reduce(
      "gf::mg_check_diagonal", op.grid.interior(),
      KOKKOS_LAMBDA(const int k, const int j, const int i, int& acc) {
        const Real d = cell_diagonal(s, k, j, i);
        const bool finite = d - d == 0;  // false for inf and NaN
        if (!(d > 0) || !finite || !(s.a(k, j, i) >= 0)) acc += 1;
      },
      Kokkos::Sum<int>(bad));
  return bad;
}

// Largest fraction of a diagonal carried by the couplings, sum_f w_f / (a + sum_f w_f) (dead cells: 0).
Real max_coupling_fraction(const CellOperator& op) {
  const CellStencil s = op.stencil();
  Real worst = 0;
  par_reduce(
      "gf::mg_coupling_fraction", op.grid.interior(),
      KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) {
        const Real d = cell_diagonal(s, k, j, i);
        const Real q = d > 0 ? (d - s.a(k, j, i)) / d : Real(0);
        acc = q > acc ? q : acc;
      },
      Kokkos::Max<Real>(worst));
  return worst;
}

// Interpolation weights toward the outer coarse neighbour, per fine cell and direction (the parent
// gets 1 - w). They depend only on the fine operator, so setup computes them once: recomputing them
// inside restriction and prolongation (16 fine cells per coarse cell) made those two a third of a
// drum V-cycle.
void compute_interpolation_weights(const CellOperator& fine, const CellOperator& coarse, const Array3& wqx,
                                   const Array3& wqy) {
  const LevelShape f = shape_of(fine);
  const Array3 wx = fine.wx, wy = fine.wy;
  const int nxc = coarse.grid.nx, nyc = coarse.grid.ny;
  par_for("gf::mg_interpolation_weights", fine.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    wqx(k, j, i) = outer_weight(wx, 1, k, j, i - f.ng, f.nx, nxc, f.periodic_x, f.ng);
    wqy(k, j, i) = outer_weight(wy, 0, k, i, j - f.ng, f.ny, nyc, f.periodic_y, f.ng);
  });
}

// Coarse rhs = P^T r, zero on dead coarse cells.
void restrict_residual(const CellOperator& fine, const Array3& wqx, const Array3& wqy, const Array3& r,
                       const CellOperator& coarse, const Array3& coarse_inv_diag, const Array3& bc) {
  const LevelShape f = shape_of(fine);
  const int ngc = coarse.grid.ng;
  par_for("gf::mg_restrict", coarse.grid.interior(), KOKKOS_LAMBDA(const int k, const int J, const int I) {
    if (coarse_inv_diag(k, J, I) == 0) {
      bc(k, J, I) = 0;
      return;
    }
    const int Jc = J - ngc, Ic = I - ngc;
    Real sum = 0;
    for (int dj = -1; dj <= 2; ++dj) {
      int jf = 2 * Jc + dj;
      if (jf < 0 || jf >= f.ny) {
        if (!f.periodic_y) continue;
        jf = wrap(jf, f.ny);
      }
      const int inner_y = dj == 0 || dj == 1;  // a fine row of coarse row Jc (its parent)
      for (int di = -1; di <= 2; ++di) {
        int iff = 2 * Ic + di;
        if (iff < 0 || iff >= f.nx) {
          if (!f.periodic_x) continue;
          iff = wrap(iff, f.nx);
        }
        const int inner_x = di == 0 || di == 1;
        const Real qx = wqx(k, jf + f.ng, iff + f.ng), qy = wqy(k, jf + f.ng, iff + f.ng);
        // Weight of (Jc, Ic) in the fine cell's interpolation: 1 - q as its parent (the 2 x 2 inside),
        // q as its outer neighbour (the ring around: with at least 2 coarse cells a direction, (Jc, Ic)
        // is the outer neighbour of every ring cell, wrapped or not).
        const Real w = (inner_x ? 1 - qx : qx) * (inner_y ? 1 - qy : qy);
        if (w != 0) sum += w * r(k, jf + f.ng, iff + f.ng);
      }
    }
    bc(k, J, I) = sum;
  });
}

// x += P xc.
void prolong_add(const CellOperator& fine, const Array3& wqx, const Array3& wqy, const Array3& x,
                 const CellOperator& coarse, const Array3& xc) {
  const LevelShape f = shape_of(fine);
  const int nxc = coarse.grid.nx, nyc = coarse.grid.ny, ngc = coarse.grid.ng;
  par_for("gf::mg_prolong_add", fine.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const int fj = j - f.ng, fi = i - f.ng;
    const Real qx = wqx(k, j, i), qy = wqy(k, j, i);
    const int I = fi / 2 + ngc, Iq = outer_coarse(fi, nxc, f.periodic_x) + ngc;
    const int J = fj / 2 + ngc, Jq = outer_coarse(fj, nyc, f.periodic_y) + ngc;
    x(k, j, i) += (1 - qy) * ((1 - qx) * xc(k, J, I) + qx * xc(k, J, Iq)) +
                  qy * ((1 - qx) * xc(k, Jq, I) + qx * xc(k, Jq, Iq));
  });
}

// z = D^-1 r (a device lambda may not be defined inside a host lambda under CUDA, hence a function).
void jacobi_precondition(const Box& box, const Array3& inv_diag, const Array4& r, const Array4& z) {
  par_for("gf::mg_coarsest_jacobi", box, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    z(0, k, j, i) = inv_diag(k, j, i) * r(0, k, j, i);
  });
}

}  // namespace

Multigrid::Multigrid(const MultigridOptions& options) : options_(options) {
  if (options_.pre_sweeps < 0 || options_.post_sweeps < 0 || options_.min_coarse_cells < 2 ||
      options_.coarsest_max_iterations < 1 || !(options_.coarsest_rtol > 0) ||
      !(options_.coarsest_sweep_max_coupling >= 0 && options_.coarsest_sweep_max_coupling <= 1) ||
      options_.coarsest_direct_cells < 0 || options_.max_levels < 0) {
    throw InputError(
        "Multigrid: invalid options (sweeps >= 0, min_coarse_cells >= 2, coarsest limits > 0, "
        "coarsest_sweep_max_coupling in [0, 1], coarsest_direct_cells >= 0, max_levels >= 0)");
  }
}

bool Multigrid::hierarchy_matches(const CellOperator& op) const {
  if (levels_.empty()) return false;
  const CellOperator& f = levels_[0].op;
  return f.grid.nx == op.grid.nx && f.grid.ny == op.grid.ny && f.grid.nz == op.grid.nz && f.grid.ng == op.grid.ng &&
         f.periodic_x == op.periodic_x && f.periodic_y == op.periodic_y;
}

void Multigrid::allocate(const CellOperator& op) {
  levels_.clear();
  Level fine;
  fine.op = op;
  fine.inv_diag = Array3("gf::mg_inv_diag_0", op.grid.nk(), op.grid.nj(), op.grid.ni());
  fine.r = Array3("gf::mg_r_0", op.grid.nk(), op.grid.nj(), op.grid.ni());
  levels_.push_back(fine);
  const int m = options_.min_coarse_cells;
  while (true) {
    const Grid& g = levels_.back().op.grid;
    if (g.nx % 2 != 0 || g.ny % 2 != 0 || g.nx / 2 < m || g.ny / 2 < m) break;
    if (options_.max_levels > 0 && int(levels_.size()) >= options_.max_levels) break;
    // A level the dense factor solves exactly is coarse enough: coarser levels of a curved wall
    // (the drum 4 or 2 cells across) approximate it badly, 16x16 drums took 105-174 PCG iterations.
    if (g.nx * g.ny <= std::min(options_.coarsest_direct_cells, DenseCholesky::max_cells())) break;
    Grid c = g;
    c.nx = g.nx / 2;
    c.ny = g.ny / 2;
    c.ng = 0;  // coarse levels need no ghosts: the stencil never reads them
    c.dx = 2 * g.dx;
    c.dy = 2 * g.dy;
    Level& parent = levels_.back();
    const std::string pn = std::to_string(levels_.size() - 1);
    parent.wqx = Array3("gf::mg_wqx_" + pn, g.nk(), g.nj(), g.ni());
    parent.wqy = Array3("gf::mg_wqy_" + pn, g.nk(), g.nj(), g.ni());
    Level lv;
    lv.op = CellOperator::zeros(c, op.periodic_x, op.periodic_y);
    lv.op.a_wall = Array3("gf::mg_a_wall_" + std::to_string(levels_.size()), c.nk(), c.nj(), c.ni());
    const std::string n = std::to_string(levels_.size());
    lv.inv_diag = Array3("gf::mg_inv_diag_" + n, c.nk(), c.nj(), c.ni());
    lv.x = Array3("gf::mg_x_" + n, c.nk(), c.nj(), c.ni());
    lv.b = Array3("gf::mg_b_" + n, c.nk(), c.nj(), c.ni());
    lv.r = Array3("gf::mg_r_" + n, c.nk(), c.nj(), c.ni());
    levels_.push_back(lv);
  }
  const Grid& g = levels_.back().op.grid;
  coarsest_ws_.reserve(1, g.nk(), g.nj(), g.ni());
}

void Multigrid::setup(const CellOperator& op) {
  op.check();
  if (!hierarchy_matches(op)) allocate(op);
  levels_[0].op = op;
  const int bad = count_bad_diagonals(op);
  if (bad > 0) {
    throw NumericalError("Multigrid: " + std::to_string(bad) +
                         " cells have a negative mass term or a non-positive / non-finite diagonal");
  }
  compute_inverse_diagonal(op, levels_[0].inv_diag);
  for (std::size_t l = 1; l < levels_.size(); ++l) {
    build_coarse_operator(levels_[l - 1].op, levels_[l].op);
    compute_interpolation_weights(levels_[l - 1].op, levels_[l].op, levels_[l - 1].wqx, levels_[l - 1].wqy);
    compute_inverse_diagonal(levels_[l].op, levels_[l].inv_diag);
  }
  const CellOperator& coarsest = levels_.back().op;
  const int cells = coarsest.grid.interior().size();
  coarsest_direct_ = cells <= options_.coarsest_direct_cells && cells <= DenseCholesky::max_cells();
  if (coarsest_direct_) coarsest_factor_.factor(coarsest);
  // The sweeps-or-CG choice (a reduction) only matters when the factor does not take the level.
  coarsest_by_sweeps_ = !coarsest_direct_ && cells <= options_.coarsest_sweep_cells &&
                        (cells > options_.coarsest_cg_cells ||
                         max_coupling_fraction(coarsest) <= options_.coarsest_sweep_max_coupling);
}

void Multigrid::vcycle(const Array3& r, const Array3& z) const {
  if (levels_.empty()) throw InputError("Multigrid::vcycle before setup");
  cycle(0, r, z);
}

void Multigrid::cycle(const int l, const Array3& b, const Array3& x) const {
  const Level& lv = levels_[l];
  if (l + 1 == num_levels()) {
    solve_coarsest(lv, b, x);
    return;
  }
  // From a zero guess the first half-sweep is x = D^-1 b on its colour, 0 on the other.
  if (options_.pre_sweeps > 0) smooth_from_zero(lv, b, x);
  else set_zero(lv.op.grid.interior(), x);
  for (int s = 0; s < options_.pre_sweeps; ++s) {
    if (s > 0) smooth(lv, b, x, 0);
    smooth(lv, b, x, 1);
  }
  lv.op.residual(b, x, lv.r);
  const Level& coarse = levels_[l + 1];
  restrict_residual(lv.op, lv.wqx, lv.wqy, lv.r, coarse.op, coarse.inv_diag, coarse.b);
  cycle(l + 1, coarse.b, coarse.x);
  prolong_add(lv.op, lv.wqx, lv.wqy, x, coarse.op, coarse.x);
  for (int s = 0; s < options_.post_sweeps; ++s) {
    smooth(lv, b, x, 1);
    smooth(lv, b, x, 0);
  }
}

// One Gauss-Seidel half-sweep over the cells of one colour; the other colour is only read. Levels
// that get smoothed have even sizes, so the colouring also holds across periodic boundaries. The
// kernel runs over the cells of the colour only (half the index range in x).
namespace {
Box colour_box(const Grid& g) {
  Box b = g.interior();
  b.iu = b.il + (b.iu - b.il + 1) / 2;
  return b;
}
}  // namespace

void Multigrid::smooth(const Level& lv, const Array3& b, const Array3& x, const int color) const {
  const CellStencil s = lv.op.stencil();
  const Array3 inv_diag = lv.inv_diag;
  par_for("gf::mg_smooth_red_black", colour_box(lv.op.grid), KOKKOS_LAMBDA(const int k, const int j, const int h) {
    const int i = s.il + 2 * (h - s.il) + ((j - s.jl + color) & 1);
    if (i >= s.iu) return;
    Real wsum, wx_nb;
    cell_couplings(s, x, k, j, i, wsum, wx_nb);
    x(k, j, i) = inv_diag(k, j, i) * (b(k, j, i) + wx_nb);
  });
}

void Multigrid::smooth_from_zero(const Level& lv, const Array3& b, const Array3& x) const {
  const CellStencil s = lv.op.stencil();
  const Array3 inv_diag = lv.inv_diag;
  par_for("gf::mg_smooth_from_zero", lv.op.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    x(k, j, i) = ((i - s.il + j - s.jl) & 1) == 0 ? inv_diag(k, j, i) * b(k, j, i) : Real(0);
  });
}

void Multigrid::solve_coarsest(const Level& lv, const Array3& b, const Array3& x) const {
  if (coarsest_direct_) {
    coarsest_factor_.solve(b, x);
    return;
  }
  const Box box = lv.op.grid.interior();
  set_zero(box, x);
  if (coarsest_by_sweeps_) {
    // Small coarsest grid: a fixed number of symmetric Gauss-Seidel sweeps. Linear and symmetric, so
    // the V-cycle stays a fixed SPD preconditioner, and a few dozen launches instead of hundreds of
    // CG iterations (which dominated whole time steps on small grids).
    for (int s = 0; s < options_.coarsest_sweeps; ++s) {
      smooth(lv, b, x, 0);
      smooth(lv, b, x, 1);
    }
    for (int s = 0; s < options_.coarsest_sweeps; ++s) {
      smooth(lv, b, x, 1);
      smooth(lv, b, x, 0);
    }
    return;
  }
  const CellOperator& op = lv.op;
  const Array3 inv_diag = lv.inv_diag;
  const auto apply = [&op](const Array4& in, const Array4& out) { op.apply(component(in, 0), component(out, 0)); };
  const auto jacobi = [&box, &inv_diag](const Array4& r, const Array4& z) {
    jacobi_precondition(box, inv_diag, r, z);
  };
  SolveControls c;
  c.rtol = options_.coarsest_rtol;
  c.max_iterations = options_.coarsest_max_iterations;
  // Not reaching coarsest_rtol only weakens the preconditioner slightly; it is not an error.
  pcg(box, apply, jacobi, as_components(b), as_components(x), coarsest_ws_, c);
}

SolveStats solve_mg_pcg(const CellOperator& op, const Multigrid& mg, const Array3& b, const Array3& x,
                        PcgWorkspace& ws, const SolveControls& controls) {
  const auto apply = [&op](const Array4& in, const Array4& out) { op.apply(component(in, 0), component(out, 0)); };
  const auto vcycle = [&mg](const Array4& r, const Array4& z) { mg.vcycle(component(r, 0), component(z, 0)); };
  return pcg(op.grid.interior(), apply, vcycle, as_components(b), as_components(x), ws, controls);
}

}  // namespace gf
