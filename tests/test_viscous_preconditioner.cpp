// The momentum solve's preconditioner at the stiffest coefficients the model makes: a bed at rest
// whose viscosity is the floor's cap (T_floor 1e-20: 1e4 times the default's), inside a drum whose
// wall is frictionless (its rigid rotation then costs no viscous work) or no-slip. And the balanced
// one-vector coarse space (solvers/balancing.hpp) on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "flow_test_util.hpp"
#include "physics/flow/flow_scene.hpp"
#include "physics/flow/flow_viscous.hpp"
#include "solvers/balancing.hpp"
#include "solvers/multigrid.hpp"
#include "tests/solver_test_problems.hpp"

namespace {

using gf::Real;
constexpr Real kPi = 3.14159265358979323846;

gf::Array4 random_components(int nc, const gf::Grid& g, std::mt19937& rng, const char* name) {
  std::uniform_real_distribution<double> U(-1, 1);
  gf::Array4 a(std::string(name), nc, g.nk(), g.nj(), g.ni());
  auto h = Kokkos::create_mirror_view(a);
  for (size_t n = 0; n < h.size(); ++n) h.data()[n] = U(rng);
  Kokkos::deep_copy(a, h);
  return a;
}

gf::Array4 like(const gf::Array4& v, const char* name) {
  return gf::Array4(std::string(name), v.extent(0), v.extent(1), v.extent(2), v.extent(3));
}

// Largest eigenvalue of M A (self-adjoint in the A inner product) by power iteration from x:
// the Rayleigh quotient (A x . M A x) / (x . A x) of the last iterate.
template <class ApplyOp, class ApplyPrec>
double largest_eigenvalue(const gf::Box& box, const ApplyOp& A, const ApplyPrec& M, gf::Array4 x, int iterations) {
  gf::Array4 ax = like(x, "power_ax"), max = like(x, "power_max");
  double lambda = 0;
  for (int n = 0; n < iterations; ++n) {
    A(x, ax);
    M(ax, max);
    lambda = gf::dot(box, ax, max) / gf::dot(box, x, ax);
    const double norm = std::sqrt(gf::dot(box, max, max));
    gf::set_zero(box, x);
    gf::axpy(box, 1 / norm, max, x);
  }
  return lambda;
}

// A settled drum bed at T_floor 1e-20 (explicit pressure step: the bed at rest, T at the floor).
std::unique_ptr<gf::Scene> resting_drum(const char* wall, int steps) {
  auto s = gf::test::build("tumbler", {"grid.nx=24", "grid.ny=24", "flow.pressure=explicit", "flow.T_floor=1e-20",
                                       "tumbler.wall_friction=coulomb", wall});
  for (int n = 0; n < steps; ++n) s->advance(s->stable_dt());
  return s;
}

}  // namespace

// B = P^T M P + Q solves its mode exactly (B A z = z), is symmetric and positive, and PCG with it
// reaches the tolerance (checked against the operator, not CG's recursive residual).
TEST(BalancedMode, SolvesItsModeExactlyAndIsSymmetricPositive) {
  // A periodic diffusion with a tiny mass term: the constant is its near-null mode. The source has
  // mean zero (a mean would put a solution of size mean / mass, whose round-off swamps the check).
  mg_test::DiffusionSpec spec;
  spec.eta = [](Real x, Real y) { return 1 + 1e4 * (x > 0.5 && y > 0.3); };
  spec.mass = [](Real, Real) { return Real(1e-9); };
  spec.source = [](Real x, Real y) { return std::sin(2 * kPi * x) * std::cos(4 * kPi * y); };
  const mg_test::Problem p = mg_test::build_problem(mg_test::unit_square(32), true, true, spec);
  const gf::Grid& g = p.op.grid;
  const gf::Box box = g.interior();
  gf::Multigrid mg;
  mg.setup(p.op);
  auto A = [&](const gf::Array4& in, const gf::Array4& out) { p.op.apply(gf::component(in, 0), gf::component(out, 0)); };
  auto M = [&](const gf::Array4& r, const gf::Array4& z) { mg.vcycle(gf::component(r, 0), gf::component(z, 0)); };
  std::mt19937 rng(3);
  const gf::Array4 z = random_components(1, g, rng, "mode"), az = like(z, "mode_az");
  A(z, az);
  gf::BalancedMode bm;
  bm.set(box, z, az);
  gf::Array4 baz = like(z, "b_az");
  bm.apply(box, M, az, baz);
  gf::Array4 diff = like(z, "diff");
  gf::subtract(box, baz, z, diff);
  EXPECT_LE(std::sqrt(gf::dot(box, diff, diff) / gf::dot(box, z, z)), 1e-12);
  const gf::Array4 x = random_components(1, g, rng, "x"), y = random_components(1, g, rng, "y");
  gf::Array4 bx = like(x, "bx"), by = like(y, "by");
  bm.apply(box, M, x, bx);
  bm.apply(box, M, y, by);
  const double xby = gf::dot(box, x, by), ybx = gf::dot(box, y, bx), xbx = gf::dot(box, x, bx);
  EXPECT_NEAR(xby, ybx, 1e-12 * (std::abs(xby) + xbx));
  EXPECT_GT(xbx, 0.0);
  // PCG with it: the true residual of the answer meets the tolerance.
  gf::Array4 b = like(x, "b"), u = like(x, "u"), r = like(x, "r");
  Kokkos::deep_copy(gf::component(b, 0), p.b);
  auto B = [&](const gf::Array4& in, const gf::Array4& out) { bm.apply(box, M, in, out); };
  gf::PcgWorkspace ws;
  gf::SolveControls c;
  c.rtol = 1e-10;
  c.max_iterations = 100;
  const gf::SolveStats st = gf::pcg(box, A, B, b, u, ws, c);
  EXPECT_TRUE(st.converged);
  A(u, r);
  gf::subtract(box, b, r, r);
  EXPECT_LE(std::sqrt(gf::dot(box, r, r) / gf::dot(box, b, b)), 1e-9);
}

// The V-cycle blocks bound the drum's operator at the floor's cap: largest eigenvalue of M A of order
// one: the tangential couplings are the node terms' (four-cell viscosity); the face's two cells
// alone would leave an eigenvalue of order 1e4 and CG hundreds of iterations.
TEST(FlowViscous, PreconditionerBoundsTheRestingDrumOperatorAtTheFloor1e20) {
  for (const char* wall : {"tumbler.wall_friction_coefficient=0", "tumbler.wall_friction_coefficient=0.5"}) {
    SCOPED_TRACE(wall);
    auto s = resting_drum(wall, 5);
    auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
    gf::FlowViscousSolver v(f.setup(), f.geometry());
    f.update_primitives();
    v.fill_velocity_ghosts(f.primitives());
    v.set_coefficients(f.primitives(), s->stable_dt());
    const auto& g = f.state().grid;
    std::mt19937 rng(17);
    auto A = [&](const gf::Array4& in, const gf::Array4& out) { v.apply_momentum(in, out, true); };
    auto M = [&](const gf::Array4& r, const gf::Array4& z) { v.precondition(r, z); };
    const double lmax = largest_eigenvalue(g.interior(), A, M, random_components(2, g, rng, "x0"), 80);
    std::printf("  resting drum, T_floor 1e-20, %s: largest eigenvalue of M A %.3f\n", wall, lmax);
    EXPECT_LT(lmax, 10.0);
  }
}

// The frictionless drum's bed at rest under the floor's cap: every step's viscous solve converges
// and takes few iterations (the former preconditioner: 600-700 a step, and 27 steps of 539 rejected
// after 1000 iterations to t = 0.1 s).
TEST(FlowViscous, FrictionlessDrumAtTheFloor1e20SolvesInFewIterations) {
  auto s = resting_drum("tumbler.wall_friction_coefficient=0", 0);
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  long long total = 0;
  int worst = 0, steps = 0;
  for (; steps < 100; ++steps) {
    s->advance(s->stable_dt());  // throws NumericalError if a solve does not converge
    total += f.last_stats().viscous_iterations;
    worst = std::max(worst, f.last_stats().viscous_iterations);
  }
  std::printf("  frictionless drum, T_floor 1e-20: %d steps, viscous CG iterations mean %.1f, max %d\n", steps,
              double(total) / steps, worst);
  EXPECT_LE(worst, 120);
}
