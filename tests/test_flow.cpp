// The flow model on its verification scenes (MODEL.md section 5): well-balanced rest, exact cooling
// laws, simple shear, and a dam break into vacuum for bounds and conservation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "flow_test_util.hpp"
#include "physics/flow/flow_scene.hpp"
#include "physics/flow/flow_viscous.hpp"
#include "physics/flow/velocity_gradient.hpp"
#include "verify/exact_solutions.hpp"

namespace {

using gf::Real;

using gf::test::build;
using gf::test::flow;
using gf::test::run_to;

// A 2-component field on g's cells (ghosts included) of values uniform in [-1, 1).
gf::Array4 random_velocity(const gf::Grid& g, std::mt19937& rng, const char* name) {
  std::uniform_real_distribution<double> U(-1, 1);
  gf::Array4 a(std::string(name), 2, g.nk(), g.nj(), g.ni());
  auto h = Kokkos::create_mirror_view(a);
  for (size_t n = 0; n < h.size(); ++n) h.data()[n] = U(rng);
  Kokkos::deep_copy(a, h);
  return a;
}

// sum over the interior of p . q for 2-component fields.
double velocity_dot(const gf::Grid& g, const gf::Array4& p, const gf::Array4& q) {
  return gf::sum_over("velocity_dot", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
    return p(0, k, j, i) * q(0, k, j, i) + p(1, k, j, i) * q(1, k, j, i);
  });
}

// Kernels live in free functions: a TEST body is a private member function, where CUDA rejects a
// device lambda (docs/portability.md).

// sum over the interior of |p - q| (l1) or (p - q)^2 (squared) for 2-component fields.
double velocity_difference(const gf::Grid& g, const gf::Array4& p, const gf::Array4& q, bool squared) {
  return gf::sum_over("velocity_difference", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
    const Real d0 = p(0, k, j, i) - q(0, k, j, i), d1 = p(1, k, j, i) - q(1, k, j, i);
    return squared ? d0 * d0 + d1 * d1 : kmath::fabs(d0) + kmath::fabs(d1);
  });
}

// Interior cells of a flow scene outside 0 <= Phi < Phimax(c), T >= 0.
int cells_out_of_bounds(const gf::Grid& g, const gf::Array4& W, const gf::Material& mat) {
  int bad = 0;
  gf::par_reduce("scan_bounds", g.interior(), KOKKOS_LAMBDA(int k, int j, int i, int& n) {
    const Real Phi = W(gf::flow::wPhi, k, j, i), T = W(gf::flow::wT, k, j, i);
    if (!(Phi >= 0) || !(Phi < gf::phimax(W(gf::flow::wC, k, j, i), mat.packing)) || !(T >= 0)) ++n;
  }, Kokkos::Sum<int>(bad));
  return bad;
}

// Interior cells outside 0 <= phi <= Phi (1 + 1e-14).
int cells_small_out_of_bounds(const gf::Grid& g, const gf::Array4& U) {
  int bad = 0;
  gf::par_reduce("scan_small_bounds", g.interior(), KOKKOS_LAMBDA(int k, int j, int i, int& n) {
    const Real P = U(gf::flow::kPhi, k, j, i), p = U(gf::flow::kSmall, k, j, i);
    if (!(p >= 0) || !(p <= P * (1 + 1e-14))) ++n;
  }, Kokkos::Sum<int>(bad));
  return bad;
}

}  // namespace

TEST(FlowLithostatic, DiscreteEquilibriumStaysAtRestFor10000Steps) {
  auto s = build("lithostatic", {"initial.state=equilibrium", "grid.ny=32"});
  const auto d0 = s->diagnostics();
  run_to(*s, 1e3, 10000);
  EXPECT_EQ(s->state().step, 10000);
  std::printf("discrete equilibrium 4x32 after 10000 steps: max |u| %.3e m/s, max T %.3e\n", flow(*s).max_speed(),
              s->diagnostics().max_T);
  EXPECT_LT(flow(*s).max_speed(), 1e-10);
  EXPECT_LT(s->diagnostics().max_T, 1e-20);
  EXPECT_NEAR(s->diagnostics().total_mass, d0.total_mass, 1e-12 * d0.total_mass);
}

TEST(FlowCooling, HaffCoolingFollowsTheExactLaw) {
  auto s = build("haff", {});
  for (double t : {0.02, 0.05, 0.1}) {
    run_to(*s, t);
    const auto e = s->error_vs_exact();
    ASSERT_TRUE(e);
    EXPECT_LT(e->linf, 1e-12) << "at t = " << t;
  }
}

TEST(FlowCooling, YieldCoolingReachesZeroInFiniteTime) {
  auto s = build("haff-yield", {});
  auto& f = flow(*s);
  const gf::Material m = f.setup().material;
  const Real Phi = 0.6, G = gf::compress_G(Phi, gf::phimax(0, m.packing));
  const Real t_star = gf::verify::yield_extinction_time(0.01, G, gf::p_yield(Phi, G, m), Phi, m);
  run_to(*s, 0.5 * t_star);
  EXPECT_LT(s->error_vs_exact()->linf, 1e-12);
  EXPECT_GT(s->diagnostics().max_T, 0.0);
  run_to(*s, 1.5 * t_star);
  EXPECT_EQ(s->diagnostics().max_T, 0.0);  // exactly zero, not a decaying tail
}

namespace {
// Mean shear stress / pressure over interior cells from the primitives, with du_x/dy centred.
double stress_ratio(gf::FlowScene<false>& f) {
  f.update_primitives();
  const auto& g = f.state().grid;
  auto W = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), f.primitives());
  const gf::Material m = f.setup().material;
  double sum = 0;
  int n = 0;
  for (int j = g.ng + 1; j < g.ng + g.ny - 1; ++j) {
    const int i = g.ng;
    const Real Phi = W(gf::flow::wPhi, 0, j, i), T = W(gf::flow::wT, 0, j, i);
    const Real G = gf::compress_G(Phi, gf::phimax(0, m.packing));
    const Real eta = gf::viscosity(Phi, T, G, gf::p_yield(Phi, G, m), m, f.setup().reg);
    const Real dudy = (W(gf::flow::wUx, 0, j + 1, i) - W(gf::flow::wUx, 0, j - 1, i)) / (2 * g.dy);
    sum += eta * dudy / W(gf::flow::wP, 0, j, i);
    ++n;
  }
  return sum / n;
}
}  // namespace

TEST(FlowShear, UniformTemperatureAndCoulombStressRatioInBothStressForms) {
  std::vector<double> T_final[2];
  int form = 0;
  for (const char* stress : {"flow.viscous_stress=symmetric", "flow.viscous_stress=gradient"}) {
    auto s = build("shear", {stress});
    run_to(*s, 0.05);
    auto& f = flow(*s);
    const auto e = s->error_vs_exact();
    EXPECT_LT(e->linf, 1e-6) << stress;
    const double ratio = stress_ratio(f), expected = gf::verify::simple_shear_stress_ratio(f.setup().material);
    EXPECT_NEAR(ratio, expected, 1e-3 * expected) << stress;
    T_final[form++] = gf::interior_to_host(f.state().grid, f.primitives(), gf::flow::wT);
  }
  for (size_t n = 0; n < T_final[0].size(); ++n) EXPECT_NEAR(T_final[0][n], T_final[1][n], 1e-9 * T_final[0][n]);
}

TEST(FlowShear, StartingFromRestTheWallsDragTheLayerToTheLinearProfile) {
  auto s = build("shear", {"initial.T=1e-3", "time.t_end=0.2"});
  auto& f = flow(*s);
  // Overwrite the linear start with a layer at rest: the walls must set it moving.
  gf::Array4 W("rest", 5, f.state().grid.nk(), f.state().grid.nj(), f.state().grid.ni());
  Kokkos::deep_copy(W, 0.0);
  auto sub = Kokkos::subview(W, 0, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL);
  Kokkos::deep_copy(sub, 0.6);
  auto subT = Kokkos::subview(W, 3, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL);
  Kokkos::deep_copy(subT, 1e-3);
  f.set_primitives(W);
  run_to(*s, 0.2);
  EXPECT_LT(s->error_vs_exact()->linf, 1e-3);
}

TEST(FlowHeating, RigidRotationHeatsOnlyTheGradientForm) {
  const Real Omega = 3, gamma = 2;
  const gf::flow::VelocityGradient rot{0, -Omega, Omega, 0}, shear{0, gamma, 0, 0};
  EXPECT_EQ(gf::flow::shear_rate2_symmetric(rot), 0.0);
  EXPECT_DOUBLE_EQ(gf::flow::shear_rate2_gradient(rot), 2 * Omega * Omega);
  EXPECT_DOUBLE_EQ(gf::flow::shear_rate2_symmetric(shear), gamma * gamma);
  EXPECT_DOUBLE_EQ(gf::flow::shear_rate2_gradient(shear), gamma * gamma);
}

TEST(FlowViscous, OperatorIsSymmetricPositiveDefiniteWithWallsAndPeriodicity) {
  for (const char* slip : {"boundary.wall_slip=no-slip", "boundary.wall_slip=free-slip"})
    for (const char* bx : {"boundary.x=periodic", "boundary.x=wall"})
      for (const char* stress : {"flow.viscous_stress=symmetric", "flow.viscous_stress=gradient"}) {
        auto s = build("shear", {slip, bx, stress, "grid.nx=8", "grid.ny=8"});
        auto& f = flow(*s);
        gf::FlowViscousSolver v(f.setup(), gf::EBGeometry{});
        f.update_primitives();
        v.set_coefficients(f.primitives(), 1e-4);
        const auto& g = f.state().grid;
        std::mt19937 rng(7);
        const gf::Array4 x = random_velocity(g, rng, "x"), y = random_velocity(g, rng, "y");
        gf::Array4 Ax("Ax", 2, g.nk(), g.nj(), g.ni()), Ay("Ay", 2, g.nk(), g.nj(), g.ni());
        v.apply_momentum(x, Ax, true);
        v.apply_momentum(y, Ay, true);
        const double xAy = velocity_dot(g, x, Ay), yAx = velocity_dot(g, y, Ax), xAx = velocity_dot(g, x, Ax);
        EXPECT_NEAR(xAy, yAx, 1e-12 * (std::abs(xAy) + std::abs(xAx))) << slip << " " << bx << " " << stress;
        EXPECT_GT(xAx, 0.0);
      }
}

// u_x = (-1)^i in one row, u_y = 0, uniform eta, periodic x. Each of the row's nx x faces
// carries Dx ux = 2/dx and each of the 2 nx y faces above and below it Dy ux = 1/dy. The gradient
// form's energy is then 2E = V eta (4 nx/dx^2 + 2 nx/dy^2); the symmetric form doubles the normal
// part and keeps the shear part: V eta (8 nx/dx^2 + 2 nx/dy^2). Without the hourglass term the node
// mean (Dy ux at a node = mean of +1/dy and -1/dy) would miss the shear part, and this mode over a
// resting bed would cost only its x faces: in a skin of no viscosity of its own it would never decay.
TEST(FlowViscous, SymmetricFormChargesAColumnAlternatingVelocityItsShear) {
  double energy[2] = {0, 0};
  for (int form = 0; form < 2; ++form) {
    auto s = build("shear", {"grid.nx=8", "grid.ny=8", "grid.lx=0.005", "grid.ly=0.01",
                             form == 0 ? "flow.viscous_stress=symmetric" : "flow.viscous_stress=gradient"});
    auto& f = flow(*s);
    gf::FlowViscousSolver v(f.setup(), gf::EBGeometry{});
    f.update_primitives();
    v.set_coefficients(f.primitives(), 1e300);  // no mass term: A is the viscous operator
    const auto& g = f.state().grid;
    gf::Array4 x("x", 2, g.nk(), g.nj(), g.ni()), Ax("Ax", 2, g.nk(), g.nj(), g.ni());
    auto h = Kokkos::create_mirror_view(x);
    Kokkos::deep_copy(h, 0.0);
    const int j0 = g.ng + g.ny / 2;
    for (int i = g.ng; i < g.ng + g.nx; ++i) h(0, 0, j0, i) = (i - g.ng) % 2 == 0 ? 1.0 : -1.0;
    Kokkos::deep_copy(x, h);
    v.apply_momentum(x, Ax, true);
    energy[form] = velocity_dot(g, x, Ax);
    if (form == 1) {
      const double dx2 = g.dx * g.dx, dy2 = g.dy * g.dy;
      const double ratio = (8 / dx2 + 2 / dy2) / (4 / dx2 + 2 / dy2);
      EXPECT_GT(energy[1], 0.0);
      EXPECT_NEAR(energy[0] / energy[1], ratio, 1e-12 * ratio)
          << "without the hourglass term: " << 8 / dx2 / (4 / dx2 + 2 / dy2);
    }
  }
}

TEST(FlowViscous, DrumOperatorIsSymmetricPositiveAndItsGhostFreePathMatches) {
  for (const char* wall : {"tumbler.wall_friction=noslip", "tumbler.wall_friction=coulomb"}) {
    auto s = build("tumbler", {wall, "grid.nx=24", "grid.ny=24", "flow.pressure=explicit"});
    auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
    for (int n = 0; n < 5; ++n) s->advance(s->stable_dt());  // the wall has set the bed moving
    gf::FlowViscousSolver v(f.setup(), f.geometry());
    ASSERT_TRUE(v.ghost_free_apply()) << "the tumbler keeps its edge cells covered";
    f.update_primitives();
    v.fill_velocity_ghosts(f.primitives());
    v.set_coefficients(f.primitives(), 1e-4);
    const auto& g = f.state().grid;
    std::mt19937 rng(11);
    const gf::Array4 x = random_velocity(g, rng, "x"), y = random_velocity(g, rng, "y");
    gf::Array4 Ax("Ax", 2, g.nk(), g.nj(), g.ni()), Ay("Ay", 2, g.nk(), g.nj(), g.ni()),
        Ax_ghosts("Ax_ghosts", 2, g.nk(), g.nj(), g.ni());
    v.apply_momentum(x, Ax, true);
    v.apply_momentum(y, Ay, true);
    v.enable_ghost_free_apply(false);
    v.apply_momentum(x, Ax_ghosts, true);
    const double xAy = velocity_dot(g, x, Ay), yAx = velocity_dot(g, y, Ax), xAx = velocity_dot(g, x, Ax);
    EXPECT_NEAR(xAy, yAx, 1e-12 * (std::abs(xAy) + std::abs(xAx))) << wall;
    EXPECT_GT(xAx, 0.0) << wall;
    // The ghost-free path is the same operator (to the last bit: the same sums in the same order).
    EXPECT_EQ(velocity_difference(g, Ax, Ax_ghosts, false), 0.0) << wall;
  }
}

TEST(FlowViscous, StackedPreconditionerIsTheTwoBlockVcycles) {
  // One V-cycle over both blocks side by side must be the two block V-cycles, to the last bit: no
  // coupling crosses the seam, so every sum only gains exact zeros (the dense coarsest factor too).
  auto s = build("tumbler", {"grid.nx=24", "grid.ny=24", "flow.pressure=explicit"});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  for (int n = 0; n < 5; ++n) s->advance(s->stable_dt());
  gf::FlowViscousSolver v(f.setup(), f.geometry());
  f.update_primitives();
  v.set_coefficients(f.primitives(), 1e-4);
  const auto& g = f.state().grid;
  std::mt19937 rng(5);
  const gf::Array4 r = random_velocity(g, rng, "r");
  gf::Array4 z1("z1", 2, g.nk(), g.nj(), g.ni()), z2("z2", 2, g.nk(), g.nj(), g.ni());
  v.precondition(r, z1);
  v.enable_stacked_preconditioner(false);
  v.precondition(r, z2);
  const double diff = velocity_difference(g, z1, z2, true);
  const double norm = velocity_dot(g, z2, z2);
  ASSERT_GT(norm, 0.0);
  EXPECT_EQ(diff, 0.0) << "relative difference " << std::sqrt(diff / norm);
}

TEST(FlowDamBreak, ColumnIntoVacuumStaysBoundedAndConservesMass) {
  auto s = build("dam-break", {"grid.nx=32", "grid.ny=16"});
  auto& f = flow(*s);
  const double m0 = s->diagnostics().total_mass;
  const gf::Material mat = f.setup().material;
  for (int step = 0; step < 300; ++step) {
    s->advance(s->stable_dt());
    f.update_primitives();
    ASSERT_EQ(cells_out_of_bounds(f.state().grid, f.primitives(), mat), 0) << "step " << step;
  }
  EXPECT_NEAR(s->diagnostics().total_mass, m0, 1e-12 * m0);
  EXPECT_GT(s->diagnostics().kinetic_energy, 0.0);  // it did collapse
}

TEST(FlowAcoustic, SmoothWaveConvergesAtSecondOrder) {
  double e[3];
  const int n[3] = {128, 256, 512};
  for (int l = 0; l < 3; ++l) {
    auto s = build("acoustic", {"grid.nx=" + std::to_string(n[l])});
    run_to(*s, 0.5262);
    e[l] = s->error_vs_exact()->l1;
  }
  for (int l = 1; l < 3; ++l) {
    const double order = std::log2(e[l - 1] / e[l]);
    std::printf("acoustic N=%d L1=%.3e order=%.3f\n", n[l], e[l], order);
    EXPECT_GT(order, 1.8);
  }
}

// Regularisations are parameters; a converged result must not hang on their values: changing a
// floor moves the solution by far less than halving the grid does.
TEST(FlowFloors, DamBreakDependsOnVacuumThresholdAndMassFloorFarLessThanOnTheGrid) {
  auto run = [](std::vector<std::string> sets) {
    auto s = build("dam-break", sets);
    run_to(*s, 0.05);
    return gf::interior_to_host(s->state().grid, s->state().U, gf::flow::kPhi);
  };
  const std::vector<double> base = run({});
  // The same run on the grid refined twice, averaged back onto the base grid (nx = 32, ny = 16).
  const std::vector<double> fine = run({"grid.nx=64", "grid.ny=32"});
  std::vector<double> fine_on_base(base.size());
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 32; ++i)
      fine_on_base[j * 32 + i] = 0.25 * (fine[(2 * j) * 64 + 2 * i] + fine[(2 * j) * 64 + 2 * i + 1] +
                                         fine[(2 * j + 1) * 64 + 2 * i] + fine[(2 * j + 1) * 64 + 2 * i + 1]);
  auto rel_l1 = [&](const std::vector<double>& a) {
    double diff = 0, norm = 0;
    for (size_t n = 0; n < base.size(); ++n) {
      diff += std::abs(a[n] - base[n]);
      norm += base[n];
    }
    return diff / norm;
  };
  const double grid_effect = rel_l1(fine_on_base);
  for (const char* floor : {"flow.Phi_vacuum=1e-13", "flow.Phi_mass_floor=1e-8"}) {
    const double floor_effect = rel_l1(run({floor}));
    std::printf("dam break: %s moves Phi by %.3e (relative L1); one grid refinement by %.3e\n", floor, floor_effect,
                grid_effect);
    EXPECT_LT(floor_effect, 0.01 * grid_effect) << floor;
  }
}

TEST(FlowFloors, SettledBedDoesNotDependOnTheTemperatureFloor) {
  std::vector<double> Phi[2];
  const char* floors[2] = {"flow.T_floor=1e-12", "flow.T_floor=1e-14"};
  for (int v = 0; v < 2; ++v) {
    auto s = build("lithostatic", {"grid.ny=8", floors[v]});
    run_to(*s, 0.1);
    Phi[v] = gf::interior_to_host(s->state().grid, s->state().U, gf::flow::kPhi);
  }
  double diff = 0, norm = 0;
  for (size_t n = 0; n < Phi[0].size(); ++n) {
    diff += std::abs(Phi[1][n] - Phi[0][n]);
    norm += Phi[0][n];
  }
  std::printf("settled bed: relative L1 difference for T_floor 1e-12 vs 1e-14: %.3e\n", diff / norm);
  EXPECT_LT(diff / norm, 1e-3);
}

// The coupled scene (segregation-packing): segregation feeds back into the packing through Phimax(c).
TEST(FlowSegregation, MixedZonePacksDenserThanAPureBedAndBoundsHold) {
  std::vector<double> Phi[2], c;
  double small0 = 0, small1 = 0;
  int v = 0;
  for (const char* packing : {"material.packing=mixture", "material.packing=constant"}) {
    auto s = build("segregation-packing", {packing, "grid.ny=16"});
    auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
    if (v == 0) small0 = s->diagnostics().total_small;
    for (int step = 0; s->state().time < 0.06; ++step) {
      s->advance(std::min(s->stable_dt(), 0.06 - s->state().time));
      ASSERT_EQ(cells_small_out_of_bounds(f.state().grid, f.state().U), 0) << "step " << step;
    }
    if (v == 0) small1 = s->diagnostics().total_small;
    f.update_primitives();
    Phi[v] = gf::interior_to_host(f.state().grid, f.primitives(), gf::flow::wPhi);
    if (v == 0) c = gf::interior_to_host(f.state().grid, f.primitives(), gf::flow::wC);
    ++v;
  }
  EXPECT_NEAR(small1, small0, 1e-12 * small0);
  int mixed = 0;
  for (size_t n = 0; n < c.size(); ++n)
    if (c[n] > 0.2 && c[n] < 0.8 && Phi[0][n] > 0.58) {
      ++mixed;
      EXPECT_GT(Phi[0][n] - Phi[1][n], 0.01) << "cell " << n << " c = " << c[n];
    }
  EXPECT_GT(mixed, 0);
  EXPECT_GT(c[0], 0.9);  // small particles collect at the bottom (from c = 0.5)
}

// history.csv's segregation index: 0 for the mixed start, 1 when every bed cell is pure, and the
// mass-weighted standard deviation over sqrt(cm (1 - cm)) for a two-valued state (host formula).
// Below Phi_vacuum (default 1e-6) a cell holds no material in the model's sense, and HLL's diffusion can leave
// phi a little above Phi there (a 16x16 drum stopped at Phi = 6.6e-12, phi = 7.6e-12). One step puts it
// back into [0, Phi]; the small mass changes by no more than the excess, the mass not at all.
TEST(FlowSegregation, SmallMassAboveThePhaseInAVacuumCellIsPutBackInBounds) {
  auto s = build("dam-break", {"segregation.enabled=true"});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  const gf::Grid g = f.state().grid;
  const int jv = g.ng + g.ny - 1, iv = g.ng + g.nx - 1;  // the top right corner: far from the column
  const double Phi_v = 5e-12, phi_v = 7e-12;
  {
    auto U = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), f.state().U);
    ASSERT_EQ(U(gf::flow::kPhi, 0, jv, iv), 0.0) << "the corner starts as vacuum";
    U(gf::flow::kPhi, 0, jv, iv) = Phi_v;
    U(gf::flow::kSmall, 0, jv, iv) = phi_v;
    Kokkos::deep_copy(f.state().U, U);
  }
  ASSERT_TRUE(f.check_state().has_value()) << "the planted state breaks phi <= Phi";
  const auto d0 = f.diagnostics();
  s->advance(s->stable_dt());
  EXPECT_FALSE(f.check_state().has_value()) << *f.check_state();
  const auto d1 = f.diagnostics();
  EXPECT_NEAR(d1.total_mass, d0.total_mass, 1e-12 * d0.total_mass);
  const double V = g.dx * g.dy;
  EXPECT_LE(std::abs(d1.total_small - d0.total_small), (phi_v - Phi_v) * V + 1e-13 * d0.total_small);
}

TEST(FlowSegregation, SegregationIndexIsZeroMixedAndOneSegregated) {
  auto s = build("segregation-packing", {"grid.ny=16"});
  auto& f = dynamic_cast<gf::FlowScene<true>&>(*s);
  EXPECT_NEAR(f.segregation_index(), 0.0, 1e-7);
  const gf::Grid g = f.state().grid;
  auto U = Kokkos::create_mirror_view(f.state().U);
  Kokkos::deep_copy(U, f.state().U);
  for (const double c_lo : {1.0, 0.75}) {
    double w = 0, wc = 0, wcc = 0;
    for (int j = g.ng; j < g.ng + g.ny; ++j)
      for (int i = g.ng; i < g.ng + g.nx; ++i) {
        const double Phi = U(gf::flow::kPhi, 0, j, i), c = j < g.ng + g.ny / 2 ? c_lo : 1 - c_lo;
        U(gf::flow::kSmall, 0, j, i) = c * Phi;
        if (Phi > 0.3) {
          w += Phi;
          wc += Phi * c;
          wcc += Phi * c * c;
        }
      }
    Kokkos::deep_copy(f.state().U, U);
    const double cm = wc / w, expected = std::sqrt((wcc / w - cm * cm) / (cm * (1 - cm)));
    std::printf("  c = %.2f below, %.2f above: index %.6f (host %.6f)\n", c_lo, 1 - c_lo, f.segregation_index(), expected);
    EXPECT_NEAR(f.segregation_index(), expected, 1e-12);
    if (c_lo == 1.0) {
      EXPECT_NEAR(expected, 1.0, 1e-12);
    }
  }
}

// A fine dam break (256x128): the column at rest is near rigid (eta dt / (Phi h^2) ~ 1e10) and its
// warm start u* = g dt leaves ||b - A u*|| ~ 6e3 ||b||; the viscous solve must still converge (it
// stagnated at 5e-7 ||b|| after 400 iterations when asked for 1e-8 ||b||) and the column must
// start to fall with mass conserved.
TEST(FlowDamBreak, FineGridSolvesConvergeFromAFarWarmStart) {
  auto s = build("dam-break", {"grid.nx=256", "grid.ny=128"});
  const double m0 = s->diagnostics().total_mass;
  for (int step = 0; step < 4; ++step) {
    ASSERT_NO_THROW(s->advance(s->stable_dt())) << "step " << step;
    const auto names = s->extra_columns();
    const auto values = s->extra_values();
    std::printf("  step %d: viscous iterations %g, relative residual %.2e\n", step, values[0], values[1]);
    EXPECT_LT(values[0], 400);  // the former iteration limit (now 1000)
  }
  EXPECT_NEAR(s->diagnostics().total_mass, m0, 1e-12 * m0);
  EXPECT_GT(s->diagnostics().kinetic_energy, 0);
}
