// Implicit-solver tests: the cell operator, the multigrid V-cycle and PCG, on exact solutions,
// constant and 1e8-contrast coefficients, with residuals checked by an independent host assembly.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <tuple>
#include <vector>

#include "solvers/multigrid.hpp"
#include "solvers/pcg.hpp"
#include "tests/solver_test_problems.hpp"

namespace mg_test {

constexpr Real kPi = 3.14159265358979323846;

Real interior_norm(const gf::Grid& g, const gf::Array3& v) {
  return std::sqrt(gf::sum_over("test_norm", g.interior(),
                                KOKKOS_LAMBDA(int k, int j, int i) { return v(k, j, i) * v(k, j, i); }));
}

Real interior_dot(const gf::Grid& g, const gf::Array3& x, const gf::Array3& y) {
  return gf::sum_over("test_dot", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) { return x(k, j, i) * y(k, j, i); });
}

void add_into(const gf::Grid& g, const gf::Array3& z, const gf::Array3& x) {
  gf::par_for("test_add_into", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) { x(k, j, i) += z(k, j, i); });
}

// Standalone multigrid: x <- x + V(b - A x); returns ||r_n|| for n = 0..cycles.
std::vector<Real> mg_iteration(const Problem& p, const gf::Multigrid& mg, const gf::Array3& x, int cycles) {
  const gf::Grid& g = p.op.grid;
  gf::Array3 r("test_r", g.nk(), g.nj(), g.ni()), z("test_z", g.nk(), g.nj(), g.ni());
  std::vector<Real> hist;
  p.op.residual(p.b, x, r);
  hist.push_back(interior_norm(g, r));
  for (int n = 0; n < cycles; ++n) {
    mg.vcycle(r, z);
    add_into(g, z, x);
    p.op.residual(p.b, x, r);
    hist.push_back(interior_norm(g, r));
  }
  return hist;
}

// Relative round-off floor of any residual b - A x evaluated in double: eps || |A| |x| || / ||b||.
Real roundoff_floor(const Problem& p, const gf::Array3& x) {
  const Host3 xh = to_host(x), bh = to_host(p.b);
  const Host3 ax = host_apply(p.op, xh, true);
  return std::numeric_limits<Real>::epsilon() * std::sqrt(host_dot(p.op.grid, ax, ax) / host_dot(p.op.grid, bh, bh));
}

// ||b - A x|| / ||b|| with A applied by the host face assembly.
Real independent_rel_residual(const Problem& p, const gf::Array3& x) {
  const Host3 xh = to_host(x), bh = to_host(p.b);
  const Host3 ax = host_apply(p.op, xh);
  const gf::Box in = p.op.grid.interior();
  Real rr = 0, bb = 0;
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il; i < in.iu; ++i) {
      rr += (bh(0, j, i) - ax(0, j, i)) * (bh(0, j, i) - ax(0, j, i));
      bb += bh(0, j, i) * bh(0, j, i);
    }
  }
  return std::sqrt(rr / bb);
}

struct Errors {
  Real max, l2;
};

Errors solution_error(const gf::Grid& g, const gf::Array3& x, const PointFn& exact) {
  const Host3 xh = to_host(x);
  const gf::Box in = g.interior();
  Errors e{0, 0};
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il; i < in.iu; ++i) {
      const Real d = std::fabs(xh(0, j, i) - exact(g.xc(i), g.yc(j)));
      e.max = std::fmax(e.max, d);
      e.l2 += d * d * g.dx * g.dy;
    }
  }
  e.l2 = std::sqrt(e.l2);
  return e;
}

gf::SolveStats solve(const Problem& p, const gf::Array3& x, Real rtol, int max_it = 200,
                     const gf::MultigridOptions& opt = gf::MultigridOptions()) {
  gf::Multigrid mg(opt);
  mg.setup(p.op);
  gf::PcgWorkspace ws;
  gf::SolveControls c;
  c.rtol = rtol;
  c.max_iterations = max_it;
  return gf::solve_mg_pcg(p.op, mg, p.b, x, ws, c);
}

gf::Array3 zeros_like(const gf::Grid& g) { return gf::Array3("test_x", g.nk(), g.nj(), g.ni()); }

// Observed orders of the solution error on n, 2n, 4n.
void expect_second_order(const std::vector<int>& ns, bool px, bool py, const DiffusionSpec& spec,
                         const PointFn& exact, const char* name) {
  std::vector<Errors> errs;
  for (int n : ns) {
    const gf::Grid g = unit_square(n);
    const Problem p = build_problem(g, px, py, spec);
    gf::Array3 x = zeros_like(g);
    const gf::SolveStats st = solve(p, x, 1e-12);
    ASSERT_TRUE(st.converged) << name << " n=" << n;
    errs.push_back(solution_error(g, x, exact));
  }
  for (std::size_t m = 1; m < errs.size(); ++m) {
    const Real order_max = std::log2(errs[m - 1].max / errs[m].max);
    const Real order_l2 = std::log2(errs[m - 1].l2 / errs[m].l2);
    std::printf("  %s n=%d->%d: max err %.3e -> %.3e (order %.3f), L2 order %.3f\n", name, ns[m - 1], ns[m],
                errs[m - 1].max, errs[m].max, order_max, order_l2);
    EXPECT_GT(order_max, 1.9) << name;
    EXPECT_GT(order_l2, 1.9) << name;
  }
}

}  // namespace mg_test

using namespace mg_test;

// (a) -lap u + u = f on the unit square, non-zero Dirichlet values through the wall terms in a.
TEST(Multigrid, DirichletHelmholtzIsSecondOrder) {
  const PointFn exact = [](Real x, Real y) { return std::sin(2 * x + 1) * std::cos(3 * y); };
  DiffusionSpec s;
  s.mass = [](Real, Real) { return Real(1); };
  s.source = [exact](Real x, Real y) { return 14 * exact(x, y); };  // (4 + 9 + 1) u
  s.wall = exact;
  expect_second_order({32, 64, 128}, false, false, s, exact, "dirichlet");
}

// (b) fully periodic Helmholtz, and periodic in x with Dirichlet walls in y.
TEST(Multigrid, PeriodicHelmholtzIsSecondOrder) {
  const PointFn exact = [](Real x, Real y) { return std::sin(2 * kPi * x) * std::cos(4 * kPi * y) + 0.5; };
  DiffusionSpec s;
  s.mass = [](Real, Real) { return Real(1); };
  s.source = [exact](Real x, Real y) { return 20 * kPi * kPi * (exact(x, y) - 0.5) + exact(x, y); };
  expect_second_order({32, 64, 128}, true, true, s, exact, "periodic");
}

TEST(Multigrid, PeriodicXDirichletYPoissonIsSecondOrder) {
  const PointFn exact = [](Real x, Real y) { return std::sin(2 * kPi * x) * std::exp(y) + y; };
  DiffusionSpec s;  // pure Poisson: SPD only through the Dirichlet walls
  s.source = [](Real x, Real y) { return (4 * kPi * kPi - 1) * std::sin(2 * kPi * x) * std::exp(y); };
  s.wall = exact;
  expect_second_order({32, 64, 128}, true, false, s, exact, "periodic-x");
}

namespace mg_test {

// Worst residual reduction of one V-cycle over cycles 2..n (the first can be faster than asymptotic).
Real worst_cycle_factor(const std::vector<Real>& hist) {
  Real worst = 0;
  for (std::size_t n = 2; n < hist.size(); ++n) worst = std::fmax(worst, hist[n] / hist[n - 1]);
  return worst;
}

// Poisson on a Dirichlet box (u = 0 walls), random initial error, zero rhs.
Problem poisson_dirichlet(int n) { return build_problem(unit_square(n), false, false, DiffusionSpec()); }

}  // namespace mg_test

// (c) Standalone V(2,2)-cycles on constant coefficients: the residual shrinks by at least 5x per
// cycle, on every grid. Dirichlet walls (through a_wall) and periodic with a small mass term.
TEST(Multigrid, VcycleFactorIsGridIndependent) {
  for (int periodic : {0, 1}) {
    for (int n : {64, 128, 256}) {
      DiffusionSpec s;
      if (periodic) s.mass = [](Real, Real) { return Real(1e-3); };
      const Problem p = build_problem(unit_square(n), periodic, periodic, s);
      gf::Multigrid mg;
      mg.setup(p.op);
      std::mt19937 rng(7);
      gf::Array3 x = random_field(p.op.grid, rng, -1, 1);
      const std::vector<Real> h = mg_iteration(p, mg, x, 8);
      const Real factor = worst_cycle_factor(h);
      std::printf("  %s n=%d levels=%d: worst factor per V-cycle %.4f, mean %.4f\n",
                  periodic ? "periodic" : "dirichlet", n, mg.num_levels(), factor, std::pow(h.back() / h[0], 1.0 / 8));
      EXPECT_LE(factor, 0.2) << "n=" << n << " periodic=" << periodic;
    }
  }
}

// (c) PCG iterations to 1e-10 barely grow with the grid.
TEST(Multigrid, PcgIterationsAreGridIndependent) {
  const PointFn exact = [](Real x, Real y) { return std::sin(2 * x + 1) * std::cos(3 * y); };
  DiffusionSpec s;
  s.source = [exact](Real x, Real y) { return 13 * exact(x, y); };
  s.wall = exact;
  std::vector<int> its;
  for (int n : {64, 128, 256}) {
    const Problem p = build_problem(unit_square(n), false, false, s);
    gf::Array3 x = zeros_like(p.op.grid);
    const gf::SolveStats st = solve(p, x, 1e-10);
    ASSERT_TRUE(st.converged);
    EXPECT_LE(independent_rel_residual(p, x), 2e-10);
    std::printf("  poisson n=%d: %d PCG iterations, rel residual %.2e\n", n, st.iterations, st.rel_residual);
    its.push_back(st.iterations);
  }
  EXPECT_LE(its.back(), its.front() + 2);
  EXPECT_LE(its.back(), 12);
}

namespace mg_test {

// A drum-like scene with 1e8 contrasts: outside a circle the cells are covered (identity rows, a
// no-slip staircase wall moving with rigid rotation); inside, a static core of huge viscosity, a
// flowing bed, and vacuum above (mass at the floor, conductance 1e-8 of the bed).
DiffusionSpec drum_scene() {
  DiffusionSpec s;
  auto r2 = [](Real x, Real y, Real xc, Real yc) { return (x - xc) * (x - xc) + (y - yc) * (y - yc); };
  s.covered = [r2](Real x, Real y) { return r2(x, y, 0.5, 0.5) > 0.47 * 0.47; };
  auto vacuum = [](Real, Real y) { return y > 0.7; };
  s.eta = [r2, vacuum](Real x, Real y) {
    if (vacuum(x, y)) return Real(1e-10);
    return r2(x, y, 0.5, 0.4) < 0.2 * 0.2 ? Real(1e6) : Real(1e-2);
  };
  s.mass = [vacuum](Real x, Real y) { return vacuum(x, y) ? Real(1e-6) : Real(1); };
  s.source = [vacuum](Real x, Real y) { return vacuum(x, y) ? Real(0) : std::sin(7 * x) + Real(0.5); };
  s.wall = [](Real, Real y) { return -(y - 0.5); };
  return s;
}

// Conductance varying smoothly over 6 orders of magnitude, Dirichlet walls.
DiffusionSpec smooth_contrast_scene() {
  DiffusionSpec s;
  s.eta = [](Real x, Real y) { return std::pow(Real(10), 3 * std::sin(2 * kPi * x) * std::sin(kPi * y)); };
  s.mass = [](Real, Real) { return Real(1); };
  s.source = [](Real x, Real y) { return std::cos(3 * x + y); };
  s.wall = [](Real x, Real) { return x; };
  return s;
}

}  // namespace mg_test

// (d) 1e8 jumps, vacuum and covered cells: PCG reaches 1e-10 in a bounded number of iterations on
// every grid, and the solution satisfies the discrete equations (host assembly of A) down to the
// round-off floor of evaluating A x, eps || |A||x| || / ||b||: with conductances of 1e6 next to masses
// of h^2 that floor lies above 1e-10, so the true residual cannot be asked to reach 1e-10 in double.
TEST(Multigrid, PcgConvergesWithCoefficientJumpsOf1e8) {
  for (int n : {64, 128, 256}) {
    const Problem p = build_problem(unit_square(n), false, false, drum_scene());
    gf::Array3 x = zeros_like(p.op.grid);
    const gf::SolveStats st = solve(p, x, 1e-10, 60);
    const Real rel = independent_rel_residual(p, x), floor = roundoff_floor(p, x);
    std::printf("  drum n=%d: %d PCG iterations, rel residual %.2e (independent %.2e, round-off floor %.2e)\n", n,
                st.iterations, st.rel_residual, rel, floor);
    EXPECT_TRUE(st.converged) << "n=" << n;
    EXPECT_LE(st.iterations, 25) << "n=" << n;
    EXPECT_LE(rel, 1e-10 + floor) << "n=" << n;
  }
}

namespace mg_test {

// The drum's geometry without jumps (perf's drum_uniform): cells outside radius 0.47 covered, a no-slip
// staircase wall moving with rigid rotation, conductance 1e-2 and mass 1 inside.
DiffusionSpec uniform_drum_scene() {
  DiffusionSpec s;
  s.covered = [](Real x, Real y) { return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) > 0.47 * 0.47; };
  s.eta = [](Real, Real) { return Real(1e-2); };
  s.mass = [](Real, Real) { return Real(1); };
  s.source = [](Real x, Real) { return std::sin(7 * x) + Real(0.5); };
  s.wall = [](Real, Real y) { return -(y - 0.5); };
  return s;
}

// Power iteration of the V-cycle's error propagation (zero rhs, random start, residual rescaled to 1
// after each cycle so the slowest mode emerges without reaching round-off); worst factor over cycles
// skip+1..cycles.
Real asymptotic_cycle_factor(const Problem& p, const gf::Multigrid& mg, int cycles, int skip) {
  const gf::Grid& g = p.op.grid;
  std::mt19937 rng(7);
  gf::Array3 x = random_field(g, rng, -1, 1), b = zeros_like(g), r = zeros_like(g), z = zeros_like(g);
  p.op.residual(b, x, r);
  Real scale = 1 / interior_norm(g, r), worst = 0;
  for (int n = 1; n <= cycles; ++n) {
    gf::par_for("test_rescale", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
      x(k, j, i) *= scale;
      r(k, j, i) *= scale;
    });
    mg.vcycle(r, z);
    add_into(g, z, x);
    p.op.residual(b, x, r);
    const Real factor = interior_norm(g, r);  // the residual was 1
    if (n > skip) worst = std::fmax(worst, factor);
    scale = 1 / factor;
  }
  return worst;
}

}  // namespace mg_test

// The staircase wall of the drum: the V-cycle's asymptotic factor stays <= 0.2 on every grid (it was
// 0.23, 0.30, 0.43 here and diverged at 1024^2 while fine cells next to a covered sibling were
// interpolated from the neighbouring coarse cell alone), and PCG iterations do not grow.
TEST(Multigrid, VcycleFactorOnTheDrumWallIsGridIndependent) {
  std::vector<int> its;
  for (int n : {64, 128, 256}) {
    const Problem p = build_problem(unit_square(n), false, false, uniform_drum_scene());
    gf::Multigrid mg;
    mg.setup(p.op);
    const Real factor = asymptotic_cycle_factor(p, mg, 20, 4);
    gf::Array3 x = zeros_like(p.op.grid);
    const gf::SolveStats st = solve(p, x, 1e-10);
    std::printf("  uniform drum n=%d: asymptotic V-cycle factor %.4f, %d PCG iterations\n", n, factor,
                st.iterations);
    EXPECT_LE(factor, 0.2) << "n=" << n;
    EXPECT_TRUE(st.converged) << "n=" << n;
    EXPECT_LE(independent_rel_residual(p, x), 1e-10 + roundoff_floor(p, x)) << "n=" << n;
    its.push_back(st.iterations);
  }
  EXPECT_LE(its.back(), its.front() + 2);
  EXPECT_LE(its.back(), 12);
}

// 1e8 jumps on the drum: the near-rigid core's mode is what is left after a few cycles; the coarsest
// level must solve it (symmetric GS sweeps there stalled the V-cycle at factor 1). PCG iterations stay
// within a couple of each other on every grid.
TEST(Multigrid, DrumWithJumpsNeitherStallsNorGrowsIterations) {
  std::vector<int> its;
  for (int n : {64, 128, 256}) {
    const Problem p = build_problem(unit_square(n), false, false, drum_scene());
    gf::Multigrid mg;
    mg.setup(p.op);
    gf::Array3 x = zeros_like(p.op.grid);
    const std::vector<Real> h = mg_iteration(p, mg, x, 10);
    const Real factor = worst_cycle_factor(h);
    gf::Array3 y = zeros_like(p.op.grid);
    const gf::SolveStats st = solve(p, y, 1e-10);
    std::printf("  drum 1e8 n=%d: worst V-cycle factor %.4f over 10 cycles from zero, %d PCG iterations\n", n,
                factor, st.iterations);
    EXPECT_LE(factor, 0.7) << "n=" << n;
    EXPECT_TRUE(st.converged) << "n=" << n;
    its.push_back(st.iterations);
  }
  EXPECT_LE(*std::max_element(its.begin(), its.end()), *std::min_element(its.begin(), its.end()) + 2);
}

// A warm start from the solution of a nearby problem needs fewer iterations than a cold one.
TEST(Multigrid, WarmStartSavesIterations) {
  const Problem p = build_problem(unit_square(128), false, false, drum_scene());
  gf::Array3 x = zeros_like(p.op.grid);
  const gf::SolveStats cold = solve(p, x, 1e-10);
  DiffusionSpec s = drum_scene();
  const PointFn f0 = s.source;
  s.source = [f0](Real x, Real y) { return f0(x, y) * Real(1.001); };
  const Problem p2 = build_problem(unit_square(128), false, false, s);
  const gf::SolveStats warm = solve(p2, x, 1e-10);
  EXPECT_TRUE(warm.converged);
  EXPECT_LT(warm.residual0, 1e-2 * cold.residual0);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LE(independent_rel_residual(p2, x), 1e-10 + roundoff_floor(p2, x));
}

namespace mg_test {

// Random SPD-by-construction coefficients: positive mass, conductances spanning 1e8, covered cells.
Problem random_problem(int nx, int ny, bool px, bool py, unsigned seed) {
  gf::Grid g = unit_square(nx);
  g.ny = ny;
  g.dy = Real(1) / ny;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<Real> eta(std::size_t(nx) * ny), covered(std::size_t(nx) * ny);
  for (std::size_t c = 0; c < eta.size(); ++c) {
    eta[c] = std::pow(Real(10), -4 + 8 * u(rng));
    covered[c] = u(rng) < 0.1;
  }
  DiffusionSpec s;
  auto index = [g](Real x, Real y) { return std::size_t(int(y / g.dy)) * g.nx + std::size_t(int(x / g.dx)); };
  s.eta = [eta, index](Real x, Real y) { return eta[index(x, y)]; };
  s.covered = [covered, index](Real x, Real y) { return covered[index(x, y)] > 0; };
  s.mass = [](Real x, Real y) { return Real(1e-3) + x * y; };
  return build_problem(g, px, py, s);
}

}  // namespace mg_test

// The device stencil equals the face-by-face host assembly, and never reads ghost cells.
TEST(CellOperator, ApplyMatchesFaceAssembly) {
  for (int periodic : {0, 1}) {
    const Problem p = random_problem(12, 10, periodic, !periodic, 11);
    std::mt19937 rng(5);
    gf::Array3 x = random_field(p.op.grid, rng, -1, 1, /*ghost=*/1e30), y = zeros_like(p.op.grid);
    p.op.apply(x, y);
    const Host3 yd = to_host(y), yh = host_apply(p.op, to_host(x));
    const gf::Box in = p.op.grid.interior();
    Real worst = 0, scale = 0;
    for (int j = in.jl; j < in.ju; ++j) {
      for (int i = in.il; i < in.iu; ++i) {
        worst = std::fmax(worst, std::fabs(yd(0, j, i) - yh(0, j, i)));
        scale = std::fmax(scale, std::fabs(yh(0, j, i)));
      }
    }
    EXPECT_LE(worst, 1e-14 * scale) << "periodic=" << periodic;
  }
}

// (e) x.Ay == y.Ax and x.Ax > 0; the V-cycle B likewise (what PCG needs of its preconditioner).
TEST(CellOperator, OperatorAndVcycleAreSymmetricPositive) {
  // Both coarsest solves: the dense factor (at 16x8) and, with it off, sweeps/CG at 4x2.
  for (int direct : {128, 0})
  for (int periodic : {0, 1}) {
    const Problem p = random_problem(32, 16, periodic, true, 23);
    const gf::Grid& g = p.op.grid;
    gf::MultigridOptions opt;
    opt.coarsest_direct_cells = direct;
    gf::Multigrid mg(opt);
    mg.setup(p.op);
    EXPECT_EQ(mg.num_levels(), direct ? 2 : 4);  // 32x16 -> 16x8 (-> 8x4 -> 4x2)
    std::mt19937 rng(9);
    gf::Array3 x = random_field(g, rng, -1, 1), y = random_field(g, rng, -1, 1);
    gf::Array3 ax = zeros_like(g), ay = zeros_like(g), bx = zeros_like(g), by = zeros_like(g);
    p.op.apply(x, ax);
    p.op.apply(y, ay);
    mg.vcycle(x, bx);
    mg.vcycle(y, by);
    const Real xay = interior_dot(g, x, ay), yax = interior_dot(g, y, ax);
    const Real xby = interior_dot(g, x, by), ybx = interior_dot(g, y, bx);
    EXPECT_LE(std::fabs(xay - yax), 1e-13 * std::sqrt(interior_dot(g, x, ax) * interior_dot(g, y, ay)));
    EXPECT_GT(interior_dot(g, x, ax), 0);
    EXPECT_LE(std::fabs(xby - ybx), 1e-9 * std::sqrt(interior_dot(g, x, bx) * interior_dot(g, y, by)));
    EXPECT_GT(interior_dot(g, x, bx), 0);
  }
}

// Setup on new coefficients of the same grid reuses the hierarchy's memory and stays correct.
TEST(Multigrid, SetupReusesMemoryOnTheSameGrid) {
  const Problem p1 = build_problem(unit_square(64), false, false, drum_scene());
  const Problem p2 = build_problem(unit_square(64), false, false, smooth_contrast_scene());
  gf::Multigrid mg;
  mg.setup(p1.op);
  const Real* coarse_a = mg.level_operator(1).a.data();
  mg.setup(p2.op);
  EXPECT_EQ(mg.level_operator(1).a.data(), coarse_a);
  gf::PcgWorkspace ws;
  gf::SolveControls c;
  c.rtol = 1e-10;
  gf::Array3 x = zeros_like(p2.op.grid);
  const gf::SolveStats st = gf::solve_mg_pcg(p2.op, mg, p2.b, x, ws, c);
  std::printf("  smooth 1e6 contrast n=64: %d PCG iterations\n", st.iterations);
  EXPECT_TRUE(st.converged);
  EXPECT_LE(st.iterations, 25);
  EXPECT_LE(independent_rel_residual(p2, x), 1e-10 + roundoff_floor(p2, x));
}

TEST(Multigrid, RejectsNonPositiveDiagonal) {
  const Problem p = random_problem(16, 16, false, false, 3);
  auto a = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.op.a);
  auto wx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.op.wx);
  auto wy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.op.wy);
  const int j = p.op.grid.ng + 3, i = p.op.grid.ng + 5;  // isolate one cell and give it no mass
  a(0, j, i) = 0;
  wx(0, j, i) = wx(0, j, i + 1) = wy(0, j, i) = wy(0, j + 1, i) = 0;
  Kokkos::deep_copy(p.op.a, a);
  Kokkos::deep_copy(p.op.wx, wx);
  Kokkos::deep_copy(p.op.wy, wy);
  gf::Multigrid mg;
  EXPECT_THROW(mg.setup(p.op), gf::NumericalError);
}

namespace mg_test {

// out_c += K (in_c - in_other): a symmetric positive semi-definite coupling of two components.
void add_coupling(const gf::Box& box, const gf::Array3& kappa, const gf::Array4& in, const gf::Array4& out) {
  gf::par_for("test_coupling", box, KOKKOS_LAMBDA(int k, int j, int i) {
    const Real d = kappa(k, j, i) * (in(0, k, j, i) - in(1, k, j, i));
    out(0, k, j, i) += d;
    out(1, k, j, i) -= d;
  });
}

}  // namespace mg_test

// PCG on a coupled 2-component operator with a block-diagonal preconditioner (one V-cycle per
// component), as the viscous step uses it; residual checked on the host. The coupling is kept below
// the cells' own terms (K = 0.3 min(a0, a1)), as the cross terms of a viscous operator are.
TEST(Pcg, CoupledTwoComponentSystemWithBlockPreconditioner) {
  const int n = 64;
  const Problem p0 = build_problem(unit_square(n), false, false, drum_scene());
  const Problem p1 = build_problem(unit_square(n), true, false, smooth_contrast_scene());
  const gf::Grid& g = p0.op.grid;
  const Host3 a0 = to_host(p0.op.a), a1 = to_host(p1.op.a);
  Host3 kappa_h("test_kappa_h", g.nk(), g.nj(), g.ni());
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) kappa_h(0, j, i) = 0.3 * std::min(a0(0, j, i), a1(0, j, i));
  gf::Array3 kappa = zeros_like(g);
  Kokkos::deep_copy(kappa, kappa_h);
  gf::Multigrid mg0, mg1;
  mg0.setup(p0.op);
  mg1.setup(p1.op);
  gf::Array4 b("test_b2", 2, g.nk(), g.nj(), g.ni()), x("test_x2", 2, g.nk(), g.nj(), g.ni());
  Kokkos::deep_copy(gf::component(b, 0), p0.b);
  std::mt19937 rng(6);
  Kokkos::deep_copy(gf::component(b, 1), random_field(g, rng, -1, 1));
  const auto apply = [&](const gf::Array4& in, const gf::Array4& out) {
    p0.op.apply(gf::component(in, 0), gf::component(out, 0));
    p1.op.apply(gf::component(in, 1), gf::component(out, 1));
    add_coupling(g.interior(), kappa, in, out);
  };
  const auto block_mg = [&](const gf::Array4& r, const gf::Array4& z) {
    mg0.vcycle(gf::component(r, 0), gf::component(z, 0));
    mg1.vcycle(gf::component(r, 1), gf::component(z, 1));
  };
  gf::PcgWorkspace ws;
  ws.reserve(2, g.nk(), g.nj(), g.ni());
  gf::SolveControls c;
  c.rtol = 1e-10;
  const gf::SolveStats st = gf::pcg(g.interior(), apply, block_mg, b, x, ws, c);
  std::printf("  coupled 2-component n=%d: %d PCG iterations\n", n, st.iterations);
  EXPECT_TRUE(st.converged);
  EXPECT_LE(st.iterations, 30);
  // Host check: b - (A0 x0 + K(x0 - x1), A1 x1 + K(x1 - x0)).
  const Host3 x0 = to_host(gf::component(x, 0)), x1 = to_host(gf::component(x, 1));
  const Host3 y0 = host_apply(p0.op, x0), y1 = host_apply(p1.op, x1);
  const Host3 b0 = to_host(gf::component(b, 0)), b1 = to_host(gf::component(b, 1));
  const gf::Box in = g.interior();
  Real rr = 0, bb = 0;
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il; i < in.iu; ++i) {
      const Real d = kappa_h(0, j, i) * (x0(0, j, i) - x1(0, j, i));
      const Real r0 = b0(0, j, i) - y0(0, j, i) - d, r1 = b1(0, j, i) - y1(0, j, i) + d;
      rr += r0 * r0 + r1 * r1;
      bb += b0(0, j, i) * b0(0, j, i) + b1(0, j, i) * b1(0, j, i);
    }
  }
  const Real floor = std::max(roundoff_floor(p0, gf::component(x, 0)), roundoff_floor(p1, gf::component(x, 1)));
  EXPECT_LE(std::sqrt(rr / bb), 1e-10 + floor);
}

// A zero right-hand side gives exactly zero, whatever the warm start.
TEST(Pcg, ZeroRightHandSideGivesZero) {
  const Problem p = random_problem(16, 16, true, true, 4);
  gf::Multigrid mg;
  mg.setup(p.op);
  std::mt19937 rng(2);
  gf::Array3 x = random_field(p.op.grid, rng, -1, 1);
  gf::PcgWorkspace ws;
  const gf::SolveStats st = gf::solve_mg_pcg(p.op, mg, zeros_like(p.op.grid), x, ws, gf::SolveControls());
  EXPECT_TRUE(st.converged);
  EXPECT_EQ(st.iterations, 0);
  EXPECT_EQ(interior_norm(p.op.grid, x), 0.0);
}

// Sizes that are not powers of two: coarsening stops at the first odd size (96x80 -> 6x5), whose
// level CG solves; a fully odd grid has one level and the "V-cycle" is that CG solve.
TEST(Multigrid, NonPowerOfTwoGrids) {
  // 96x80 coarsens to 12x10, which the dense factor solves (<= 128 cells); 45x45 cannot coarsen.
  for (auto [nx, ny, levels] : {std::tuple<int, int, int>{96, 80, 4}, {45, 45, 1}}) {
    gf::Grid g = unit_square(nx);
    g.ny = ny;
    g.dy = Real(1) / ny;
    const Problem p = build_problem(g, true, false, smooth_contrast_scene());
    gf::Multigrid mg;
    mg.setup(p.op);
    EXPECT_EQ(mg.num_levels(), levels);
    gf::Array3 x = zeros_like(g);
    gf::PcgWorkspace ws;
    gf::SolveControls c;
    c.rtol = 1e-10;
    const gf::SolveStats st = gf::solve_mg_pcg(p.op, mg, p.b, x, ws, c);
    std::printf("  %dx%d (%d levels): %d PCG iterations\n", nx, ny, mg.num_levels(), st.iterations);
    EXPECT_TRUE(st.converged);
    EXPECT_LE(st.iterations, 15);
    EXPECT_LE(independent_rel_residual(p, x), 1e-10 + roundoff_floor(p, x));
  }
}

// A random right-hand side on the live cells (covered ones keep b = 0).
mg_test::Problem with_random_rhs(mg_test::Problem p, unsigned seed) {
  auto bh = Kokkos::create_mirror_view(p.b);
  auto ah = Kokkos::create_mirror_view(p.op.a);
  Kokkos::deep_copy(ah, p.op.a);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-1, 1);
  const gf::Box in = p.op.grid.interior();
  for (int j = in.jl; j < in.ju; ++j)
    for (int i = in.il; i < in.iu; ++i) bh(0, j, i) = u(rng);
  Kokkos::deep_copy(p.b, bh);
  return p;
}

// The coarsest-level factor solves A x = b exactly: residual at the round-off floor of evaluating
// A x (host face assembly) on random 1e8-contrast operators with covered cells, periodic in either
// direction, including 1- and 2-cell periodic widths where several faces join the same two cells.
TEST(DenseCholesky, SolvesSmallOperatorsExactly) {
  const std::tuple<int, int, bool, bool> shapes[] = {{7, 5, false, false}, {8, 6, true, false}, {6, 9, false, true},
                                                     {4, 4, true, true},   {2, 5, true, false}, {1, 6, true, true},
                                                     {12, 10, true, true}};
  unsigned seed = 11;
  for (const auto& [nx, ny, px, py] : shapes) {
    const mg_test::Problem p = with_random_rhs(mg_test::random_problem(nx, ny, px, py, seed), seed);
    ++seed;
    gf::DenseCholesky chol;
    chol.factor(p.op);
    gf::Array3 x = mg_test::zeros_like(p.op.grid);
    chol.solve(p.b, x);
    const Real res = mg_test::independent_rel_residual(p, x), floor = mg_test::roundoff_floor(p, x);
    std::printf("  %dx%d periodic (%d, %d): rel residual %.2e (round-off floor %.2e)\n", nx, ny, int(px), int(py), res,
                floor);
    EXPECT_LE(res, 100 * floor + 1e-13) << nx << "x" << ny;
  }
}

// A V-cycle whose hierarchy is a single level the factor solves is the exact inverse.
TEST(Multigrid, SingleDirectLevelIsAnExactSolve) {
  const mg_test::Problem p = with_random_rhs(mg_test::random_problem(11, 9, false, true, 5), 5);
  gf::Multigrid mg;
  mg.setup(p.op);
  ASSERT_EQ(mg.num_levels(), 1);
  gf::Array3 x = mg_test::zeros_like(p.op.grid);
  mg.vcycle(p.b, x);
  EXPECT_LE(mg_test::independent_rel_residual(p, x), 100 * mg_test::roundoff_floor(p, x) + 1e-13);
}
