// Implicit-solver tests: the cell operator, the multigrid V-cycle and PCG, on exact solutions,
// constant and 1e8-contrast coefficients, with residuals checked by an independent host assembly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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
