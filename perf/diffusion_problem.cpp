#include "perf/diffusion_problem.hpp"

#include "perf/bench_common.hpp"

namespace gf::bench {

const char* case_name(DiffusionCase c) {
  switch (c) {
    case DiffusionCase::SquarePoisson: return "square_poisson";
    case DiffusionCase::DrumUniform: return "drum_uniform";
    case DiffusionCase::DrumContrast: return "drum_contrast_1e8";
  }
  return "?";
}

namespace {

struct Coefficients {
  DiffusionCase kind;
  // Outside the domain, or outside the drum: a wall for its fluid neighbours.
  KOKKOS_INLINE_FUNCTION bool covered(Real x, Real y) const {
    if (x < 0 || x > 1 || y < 0 || y > 1) return true;
    return kind != DiffusionCase::SquarePoisson && sqr(x - 0.5) + sqr(y - 0.5) > sqr(0.47);
  }
  KOKKOS_INLINE_FUNCTION Real eta(Real x, Real y) const {
    if (kind == DiffusionCase::SquarePoisson) return 1;
    return kind == DiffusionCase::DrumContrast && sqr(x - 0.5) + sqr(y - 0.4) < sqr(0.2) ? Real(1e6) : Real(1e-2);
  }
  KOKKOS_INLINE_FUNCTION Real mass(Real, Real y) const {
    if (kind == DiffusionCase::SquarePoisson) return 0;
    return kind == DiffusionCase::DrumContrast && y > Real(0.7) ? Real(1e-6) : Real(1);
  }
};

}  // namespace

DiffusionProblem make_diffusion_problem(int n, DiffusionCase kind) {
  const Grid g = square_grid(n);
  DiffusionProblem p{CellOperator::zeros(g, false, false), Array3("diffusion_b", g.nk(), g.nj(), g.ni())};
  p.op.a_wall = Array3("diffusion_a_wall", g.nk(), g.nj(), g.ni());
  const Array3 a = p.op.a, aw = p.op.a_wall, wx = p.op.wx, wy = p.op.wy, b = p.b;
  const Box in = g.interior();
  const Real vol = g.dx * g.dy;
  const Coefficients D{kind};
  // Face conductance eta_f * area / h with area / h = 1 on square cells; 0 unless both are fluid.
  par_for("bench_diffusion_wx", Box{in.kl, in.ku, in.jl, in.ju, in.il + 1, in.iu},
          KOKKOS_LAMBDA(const int k, const int j, const int i) {
            const Real y = g.yc(j), x0 = g.xc(i - 1), x1 = g.xc(i);
            if (D.covered(x0, y) || D.covered(x1, y)) return;
            const Real e0 = D.eta(x0, y), e1 = D.eta(x1, y);
            wx(k, j, i) = 2 * e0 * e1 / (e0 + e1);
          });
  par_for("bench_diffusion_wy", Box{in.kl, in.ku, in.jl + 1, in.ju, in.il, in.iu},
          KOKKOS_LAMBDA(const int k, const int j, const int i) {
            const Real x = g.xc(i), y0 = g.yc(j - 1), y1 = g.yc(j);
            if (D.covered(x, y0) || D.covered(x, y1)) return;
            const Real e0 = D.eta(x, y0), e1 = D.eta(x, y1);
            wy(k, j, i) = 2 * e0 * e1 / (e0 + e1);
          });
  // Mass, wall conductance eta / (h/2) * area = 2 eta per covered neighbour, rhs with the wall
  // value u = -(y - 0.5) (rigid rotation's x velocity) at the face centre.
  par_for("bench_diffusion_cells", in, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real x = g.xc(i), y = g.yc(j);
    if (D.covered(x, y)) {
      a(k, j, i) = 1;
      return;
    }
    const Real e = D.eta(x, y);
    const Real fx[4] = {x - g.dx, x + g.dx, x, x}, fy[4] = {y, y, y - g.dy, y + g.dy};
    Real wall = 0, rhs = vol * (kmath::sin(7 * x) + Real(0.5)) * (D.mass(x, y) < Real(1e-3) && D.mass(x, y) > 0 ? 0 : 1);
    for (int f = 0; f < 4; ++f) {
      if (!D.covered(fx[f], fy[f])) continue;
      wall += 2 * e;
      rhs += 2 * e * -(Real(0.5) * (y + fy[f]) - Real(0.5));
    }
    a(k, j, i) = D.mass(x, y) * vol + wall;
    aw(k, j, i) = wall;
    b(k, j, i) = rhs;
  });
  Kokkos::fence();
  return p;
}

}  // namespace gf::bench
