// A bed that settles from a uniform start must come to rest everywhere, its partly filled surface
// row and the dilute skin above it included, at any width and resolution; an x-uniform bed must stay
// x-uniform. Two parameter sets: MODEL.md's defaults (the shipped lithostatic case), and a softer bed
// (T0 0.3, Phi0 0.5, with flow.T_floor 1e-6), whose skin is the harder one to bring to rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

#include "flow_test_util.hpp"
#include "kernels/allspeed.hpp"
#include "kernels/hydrostatic.hpp"
#include "physics_fixtures.hpp"
#include "verify/convergence.hpp"

namespace {

using gf::Real;
using gf::test::build;
using gf::test::flow;
using gf::test::run_to;

// Column masses (sum over j of Phi dy, per column i) and max |u_x| over the interior of a 2D flow scene.
struct ColumnSpread {
  double mass_spread = 0;  // (max - min) / mean of the column masses
  double max_ux = 0;       // m/s
};

ColumnSpread column_spread(const gf::FlowScene<false>& f) {
  const auto& g = f.state().grid;
  f.update_primitives();
  const std::vector<double> Phi = gf::interior_to_host(g, f.state().U, gf::flow::kPhi);
  const std::vector<double> ux = gf::interior_to_host(g, f.primitives(), gf::flow::wUx);
  std::vector<double> col(g.nx, 0.0);
  ColumnSpread r;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      col[i] += Phi[size_t(j) * g.nx + i] * g.dy;
      r.max_ux = std::max(r.max_ux, std::abs(ux[size_t(j) * g.nx + i]));
    }
  double lo = col[0], hi = col[0], mean = 0;
  for (double m : col) {
    lo = std::min(lo, m);
    hi = std::max(hi, m);
    mean += m / g.nx;
  }
  r.mass_spread = (hi - lo) / mean;
  return r;
}

// The softer bed's parameter set (without the grid and the time).
const std::vector<std::string> kIssueSet = {"material.T0=0.3",        "material.Phi0=0.5",      "material.packing=constant",
                                            "material.Phimax=0.64",   "grid.ly=0.15",           "initial.bed_height=0.8",
                                            "initial.Phi=0.58",       "flow.T_floor=1e-6"};

struct Settled {
  double max_speed = 0;     // m/s, every interior cell
  double mass_error = 0;    // relative
  double mass_spread = 0;   // relative spread of the column masses
  double max_Phi_over_Phimax = 0;
  double skin_Phi = 0;      // the largest Phi below Phi0 (the partly filled surface row)
  double max_uy = 0;        // m/s, every interior cell
  double bed_max_speed = 0; // m/s, cells with Phi >= Phi0
  double l1 = 0;            // L1 error of Phi / Phi0 against the exact settled column's cell averages
};

// Settles an nx x ny bed of square cells (lx = nx ly / ny) from its uniform start to t_end.
Settled settle(std::vector<std::string> sets, int nx, int ny, double ly, double t_end) {
  sets.push_back("grid.nx=" + std::to_string(nx));
  sets.push_back("grid.ny=" + std::to_string(ny));
  sets.push_back("grid.lx=" + std::to_string(nx * ly / ny));
  sets.push_back("boundary.x=periodic");
  auto s = build("lithostatic", sets);
  auto& f = flow(*s);
  const double m0 = s->diagnostics().total_mass;
  run_to(*s, t_end);
  Settled r;
  r.max_speed = f.max_speed();
  r.mass_error = std::abs(s->diagnostics().total_mass - m0) / m0;
  r.mass_spread = column_spread(f).mass_spread;
  const gf::Grid& g = f.state().grid;
  const std::vector<double> Phi = gf::interior_to_host(g, f.primitives(), gf::flow::wPhi);
  const std::vector<double> c = gf::interior_to_host(g, f.primitives(), gf::flow::wC);
  const std::vector<double> ux = gf::interior_to_host(g, f.primitives(), gf::flow::wUx);
  const std::vector<double> uy = gf::interior_to_host(g, f.primitives(), gf::flow::wUy);
  const gf::Material& mat = f.setup().material;
  for (size_t n = 0; n < Phi.size(); ++n) {
    r.max_Phi_over_Phimax = std::max(r.max_Phi_over_Phimax, Phi[n] / gf::phimax(c[n], mat.packing));
    if (Phi[n] < mat.Phi0) r.skin_Phi = std::max(r.skin_Phi, Phi[n]);
    r.max_uy = std::max(r.max_uy, std::abs(uy[n]));
    if (Phi[n] >= mat.Phi0) r.bed_max_speed = std::max(r.bed_max_speed, std::hypot(ux[n], uy[n]));
  }
  r.l1 = s->error_vs_exact()->l1;
  std::printf("settled bed %dx%d at t = %g s: max |u| %.3e m/s (|u_y| %.3e, in the bed %.3e), column-mass spread "
              "%.3e, mass error %.3e, max Phi/Phimax %.4f, skin Phi %.3g, L1(Phi/Phi0) %.3e\n",
              nx, ny, t_end, r.max_speed, r.max_uy, r.bed_max_speed, r.mass_spread, r.mass_error,
              r.max_Phi_over_Phimax, r.skin_Phi, r.l1);
  return r;
}

void expect_rest(const Settled& r, const char* what) {
  EXPECT_LE(r.max_speed, 1e-10) << what;
  EXPECT_LE(r.mass_spread, 1e-12) << what;
  EXPECT_LE(r.mass_error, 1e-12) << what;
  EXPECT_LT(r.max_Phi_over_Phimax, 1) << what;
}

}  // namespace

// Grids 4 to 64 cells wide and 8 to 40 high, the skin a partly filled row in each. Short beds need
// the skin merge and the top row's support (kernels/hydrostatic.hpp): a top row between Phi0 and
// the packing that carries its half weight has no other discrete rest state. Every one must be below
// 1e-10 m/s by t = 3 s.
TEST(FlowSettledBed, ComesToRestEverywhereAtTheIssueParameters) {
  const int grids[][2] = {{4, 8}, {4, 12}, {4, 16}, {4, 20}, {8, 40}, {16, 20}, {64, 12}};
  for (const auto& n : grids) {
    const std::string what = std::to_string(n[0]) + "x" + std::to_string(n[1]);
    const Settled r = settle(kIssueSet, n[0], n[1], 0.15, 3.0);
    expect_rest(r, what.c_str());
    EXPECT_GT(r.skin_Phi, 0) << what << ": the test needs a partly filled surface row";
  }
}

// The same beds under the implicit (all-speed) pressure step. Its free-surface faces are explicit
// (kernels/allspeed.hpp) and carry the same rest treatments: a resting skin's whole weight is on its
// low face, the row under it carries it (and its own half weight) at rest, and a skin on a row with
// room falls in. Without them a pressureless skin hangs on the top row's yield viscosity, skin
// falling and row rising, a stationary velocity that moves no mass. The slowest grids (4x12, 64x12)
// need until t = 10 s. The solves run to 1e-12, as in the x-uniform test: at the default 1e-9 the
// solvers' own error spreads the column masses beyond the 1e-12 asserted.
TEST(FlowSettledBed, ImplicitStepComesToRestEverywhereAtTheIssueParameters) {
  const int grids[][2] = {{4, 8}, {4, 12}, {4, 16}, {4, 20}, {4, 80}, {8, 40}, {16, 20}, {64, 12}};
  std::vector<std::string> sets = kIssueSet;
  sets.push_back("flow.pressure=implicit");
  sets.push_back("flow.solver_rtol=1e-12");
  for (const auto& n : grids) {
    const std::string what = std::to_string(n[0]) + "x" + std::to_string(n[1]) + " implicit";
    const Settled r = settle(sets, n[0], n[1], 0.15, 10.0);
    expect_rest(r, what.c_str());
    EXPECT_GT(r.skin_Phi, 0) << what << ": the test needs a partly filled surface row";
  }
}

// MODEL.md's defaults, the floor flow.T_floor = 1e-20 included: every cell of 4x16, 16x16 and 64x8
// is below 1e-10 m/s by t = 3 s, the skin's horizontal velocity included (the symmetric stress's
// hourglass term charges a column-alternating u_x, which the node-mean shear does not see), the
// column masses equal. A higher floor leaves the capped yield viscosity's slow creep (next test).
// The solves run to 1e-12, as in the x-uniform test: at the default 1e-9 the solvers' own error
// spreads the column masses beyond the 1e-12 asserted.
TEST(FlowSettledBed, ComesToRestEverywhereAtTheModelDefaults) {
  const int grids[][2] = {{4, 16}, {16, 16}, {64, 8}};
  for (const auto& n : grids) {
    const std::string what = std::to_string(n[0]) + "x" + std::to_string(n[1]);
    const Settled r = settle({"flow.solver_rtol=1e-12"}, n[0], n[1], 0.1, 3.0);
    expect_rest(r, what.c_str());
    EXPECT_GT(r.skin_Phi, 0) << what << ": the test needs a partly filled surface row";
  }
}

// The same at the defaults under the implicit step. Its free-surface faces move mass by advection
// alone (kernels/allspeed.hpp), so the rising bed packs its top row beyond what it carries; the shed
// (a resting top row passes what it holds beyond its support up into the skin) brings the row to the
// explicit scheme's state and the bed to rest, more slowly on finer grids (hence t = 55 s). The
// settled column is the explicit scheme's: L1 within 25% of the explicit L1 on the same grid
// (`granflow verify lithostatic` at t = 14 s).
TEST(FlowSettledBed, ImplicitStepComesToRestEverywhereAtTheModelDefaults) {
  struct Case {
    int nx, ny;
    double l1_explicit;  // the explicit scheme's settled L1 on the same grid (0: not measured)
  };
  const Case cases[] = {{4, 16, 2.1123e-4}, {16, 16, 0}, {64, 8, 0}, {4, 32, 8.8172e-5}};
  for (const Case& c : cases) {
    const std::string what = std::to_string(c.nx) + "x" + std::to_string(c.ny) + " implicit";
    const Settled r = settle({"flow.pressure=implicit", "flow.solver_rtol=1e-12"}, c.nx, c.ny, 0.1, 55.0);
    expect_rest(r, what.c_str());
    EXPECT_GT(r.skin_Phi, 0) << what << ": the test needs a partly filled surface row";
    if (c.l1_explicit > 0) {
      EXPECT_LE(r.l1, 1.25 * c.l1_explicit) << what;
    }
  }
}

// Why finer beds at the defaults creep for longer, and that it is the regularisation's: a cell
// cooled to T = 0 is rigid in the model (eta = eta0 p_y / sqrt(T) diverges), the floor
// flow.T_floor caps it at eta0 p_y / sqrt(T_floor) (MODEL.md), and the capped bed creeps like a
// Kelvin-Voigt solid under the small imbalance left when it froze, at a speed inversely
// proportional to the cap. On 4x32 the speed at a given time is proportional to sqrt(T_floor), its
// decay (the scheme's relaxation of the imbalance) the same at every floor. In the model's limit
// T_floor -> 0 the bed rests; at 1e-20 it is below 1e-10 m/s everywhere by t = 6 s.
TEST(FlowSettledBed, DefaultsCreepIsTheViscosityCapsAndStopsWithIt) {
  const auto speed_at = [](const char* floor, std::initializer_list<double> times) {
    auto s = build("lithostatic", {std::string("flow.T_floor=") + floor, "grid.nx=4", "grid.ny=32",
                                   "grid.lx=0.0125", "boundary.x=periodic"});
    std::vector<double> speeds;
    for (double t : times) {
      run_to(*s, t);
      speeds.push_back(flow(*s).max_speed());
      std::printf("4x32 at the defaults, T_floor %s, t = %g s: max |u| %.3e m/s\n", floor, t, speeds.back());
    }
    return speeds;
  };
  const std::vector<double> at16 = speed_at("1e-16", {2.0});
  const std::vector<double> at20 = speed_at("1e-20", {2.0, 6.0});
  // sqrt(1e-16 / 1e-20) = 100: the creep is the cap's, within 10%.
  EXPECT_NEAR(at16[0] / at20[0], 100.0, 10.0);
  EXPECT_LE(at20[1], 1e-10);
  EXPECT_LT(at20[1], at20[0]);
}

// A uniform bed under periodic x must stay x-uniform: column masses equal and u_x at round-off,
// after one step and after 200. Guards the viscous operator against counting the faces between two
// ghost cells, which would double the first and last columns' vertical coupling under periodic x.
// The implicit solves run to flow.solver_rtol = 1e-12 here: the red-black Gauss-Seidel smoother of
// the MG preconditioner is not invariant under a shift by one cell, so the solves' own error varies
// in x, and at the default 1e-9 it alone spreads the column masses by about 1e-12 in 200 steps; the
// operator itself is tested, not the solver tolerance.
TEST(FlowLithostatic, XUniformBedStaysXUniformUnderPeriodicX) {
  for (int nx : {4, 8}) {
    // Square cells: lx = nx dy with the case file's ly = 0.1 and ny = 32.
    const std::string lx = "grid.lx=" + std::to_string(nx * 0.1 / 32);
    auto s = build("lithostatic", {"grid.nx=" + std::to_string(nx), lx, "grid.ny=32", "boundary.x=periodic",
                                   "flow.solver_rtol=1e-12"});
    auto& f = flow(*s);
    for (long long steps : {1LL, 200LL}) {
      run_to(*s, 1e3, steps);
      ASSERT_EQ(s->state().step, steps);
      const ColumnSpread r = column_spread(f);
      std::printf("x-uniform bed %dx32 after %lld steps: column-mass spread %.3e, max |u_x| %.3e m/s\n", nx, steps,
                  r.mass_spread, r.max_ux);
      EXPECT_LE(r.mass_spread, 1e-13) << nx << "x32 after " << steps << " steps";
      EXPECT_LE(r.max_ux, 1e-14) << nx << "x32 after " << steps << " steps";
    }
  }
}

// `granflow verify lithostatic` on the settled state: the error against the exact column's cell
// averages, the partly filled surface cell included, converges (second order). Run on the softer
// bed's parameters, which settle to 1e-10 m/s within t = 4 s at these grids.
TEST(FlowSettledBed, VerifyLithostaticConvergesOnTheSettledState) {
  gf::VerifyOptions opt;
  opt.name = "lithostatic";
  opt.levels = 2;
  opt.overrides = kIssueSet;
  for (const char* s : {"time.t_end=4", "grid.ny=20", "grid.lx=0.03"}) opt.overrides.push_back(s);
  const auto rows = gf::run_convergence(opt);
  ASSERT_EQ(rows.size(), 2u);
  std::printf("%s", gf::format_table(opt.name, rows).c_str());
  EXPECT_EQ(rows[1].nx, 4);  // verify.refine = "y": a column uniform in x keeps its width
  EXPECT_GE(rows[1].order_l1, 1.5);
}

// granflow verify takes the case's [verify] grid and end time (lithostatic: from 4x8, to t = 14 s),
// and the command line's grid.ny or time.t_end where it sets them.
TEST(FlowSettledBed, VerifyTakesTheCasesVerifySectionUnlessTheCommandLineSetsTheGrid) {
  gf::VerifyOptions opt;
  opt.name = "lithostatic";
  opt.levels = 2;
  opt.overrides = {"verify.t_end=0.002"};
  auto rows = gf::run_convergence(opt);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].ny, 8);
  EXPECT_EQ(rows[1].ny, 16);
  EXPECT_LT(rows[1].steps, 1000);  // 0.002 s, not the section's 14 s
  opt.overrides = {"grid.ny=12", "time.t_end=0.002"};
  rows = gf::run_convergence(opt);
  EXPECT_EQ(rows[0].ny, 12);
  EXPECT_EQ(rows[1].ny, 24);
  EXPECT_LT(rows[1].steps, 1000);
}

// The skin merge of kernels/hydrostatic.hpp, point by point: a skin at rest on a top row that cannot
// carry it falls in; the flux stops where the row carries the skin, fades out with the cells' speed
// and across Phi0 on either side, and never moves more than cfl / 2 of the skin
// per explicit (acoustic) step.
TEST(FlowSettledBed, SkinFallsIntoTheRowUnderItOnlyWhereThatRowHasRoom) {
  const gf::Material mat = gf::test::tumbler_material();
  const Real g = -9.81, h = 0.01, vac = 1e-6;
  const auto cell = [&](Real Phi, Real p, Real un) {
    return gf::CellPrim{Phi, un, Real(0), Real(0), Real(0.5), p};
  };
  const gf::CellPrim skin = cell(0.02, 0, 0);
  const Real carries = 0.5 * 9.81 * 0.57 * h + 9.81 * 0.02 * h;  // the row's half weight and the skin
  const auto flux_into = [&](const gf::CellPrim& C, const gf::CellPrim& B) {
    return gf::skin_merge_flux(C, B, g, h, mat, vac);
  };
  // Room: the row's p below what it must carry. The flux falls as p rises and is zero from there on.
  Real last = 1e30;
  for (Real frac : {0.0, 0.25, 0.5, 0.75, 0.999}) {
    const Real F = flux_into(skin, cell(0.57, frac * carries, 0));
    EXPECT_GT(F, 0) << frac;
    EXPECT_LT(F, last) << frac;
    last = F;
    // Bounded by half the row's sound speed: an acoustic step (dt <= cfl h / c) moves <= cfl / 2 of it.
    const Real c = std::sqrt(gf::sound_speed2(0.57, 0, 0.5, mat));
    EXPECT_LE(F, 0.5 * c * skin.Phi) << frac;
  }
  EXPECT_EQ(flux_into(skin, cell(0.57, carries, 0)), 0);
  EXPECT_EQ(flux_into(skin, cell(0.57, 2 * carries, 0)), 0);
  // Only at rest: from 1% of a cell's free-fall speed on (a skin falling onto the row, or a drum's
  // turning surface, skin and row moving together) nothing merges.
  const gf::CellPrim row = cell(0.57, 0.2 * carries, 0);
  const Real u_still = 0.01 * std::sqrt(9.81 * h);
  EXPECT_GT(flux_into(cell(0.02, 0, -0.5 * u_still), row), 0);
  EXPECT_LT(flux_into(cell(0.02, 0, -0.5 * u_still), row), flux_into(skin, row));
  EXPECT_EQ(flux_into(cell(0.02, 0, -u_still), row), 0);
  EXPECT_EQ(flux_into(cell(0.02, 0, 2 * u_still), cell(0.57, 0.2 * carries, 2 * u_still)), 0);
  // Continuous across Phi0 on both sides: nothing switches on as a cell crosses it.
  EXPECT_EQ(flux_into(cell(mat.Phi0, 0, 0), row), 0);
  EXPECT_LT(flux_into(cell(mat.Phi0 * (1 - 1e-6), 0, 0), row), 1e-3 * flux_into(cell(0.98 * mat.Phi0, 0, 0), row));
  EXPECT_EQ(flux_into(skin, cell(mat.Phi0, 0, 0)), 0);
  EXPECT_LT(flux_into(skin, cell(mat.Phi0 * (1 + 1e-6), 0, 0)), 1e-3 * flux_into(skin, row));
  // A skin at twice the vacuum threshold keeps what it has (a vacuum cell takes HLL's diffusion).
  EXPECT_EQ(flux_into(cell(2 * vac, 0, 0), row), 0);
  EXPECT_GT(flux_into(cell(3 * vac, 0, 0), row), 0);
}

// The shed of kernels/allspeed.hpp, point by point: a top row at rest under a skin passes up only what
// it holds beyond its half weight and the skin's (removing it leaves the row's EOS pressure at exactly
// that support), nothing at or below the support, nothing once moving or across Phi0, and the face
// flux points against g on either orientation, capped by the caller's speed.
TEST(FlowSettledBed, TopRowShedsOnlyWhatItHoldsBeyondItsSupport) {
  const gf::Material mat = gf::test::tumbler_material();
  const Real g = -9.81, h = 0.01, c = 0.5;
  const Real Pm = gf::phimax(c, mat.packing);
  const auto eos = [&](Real Phi, Real T) { return gf::pressure(Phi, T, gf::compress_G(Phi, Pm), mat); };
  const auto cell = [&](Real Phi, Real T, Real un) { return gf::CellPrim{Phi, un, Real(0), T, c, eos(Phi, T)}; };
  const gf::CellPrim skin = cell(0.02, 0, 0);
  for (const Real T : {0.0, 1e-8}) {
    const Real carried = 0.5 * 9.81 * 0.6 * h + 9.81 * skin.Phi * h;
    const gf::CellPrim row = cell(0.6, T, 0);
    ASSERT_GT(row.p, carried);
    const Real excess = gf::surface_shed_excess(skin, row, g, h, mat);
    EXPECT_GT(excess, 0);
    EXPECT_NEAR(eos(row.Phi - excess, T), carried, 1e-12 * carried) << T;
  }
  // At or below the support: nothing (that is the skin merge's side).
  const Real support = 0.5 * 9.81 * 0.57 * h + 9.81 * skin.Phi * h;
  gf::CellPrim at_support = cell(0.57, 0, 0);
  at_support.p = support;
  EXPECT_EQ(gf::surface_shed_excess(skin, at_support, g, h, mat), 0);
  at_support.p = 0.5 * support;
  EXPECT_EQ(gf::surface_shed_excess(skin, at_support, g, h, mat), 0);
  // Only at rest, and faded out across Phi0 on either side.
  const gf::CellPrim row = cell(0.6, 0, 0);
  const Real still = gf::surface_shed_excess(skin, row, g, h, mat);
  const Real u_still = 0.01 * std::sqrt(9.81 * h);
  EXPECT_LT(gf::surface_shed_excess(skin, cell(0.6, 0, 0.5 * u_still), g, h, mat), still);
  EXPECT_EQ(gf::surface_shed_excess(skin, cell(0.6, 0, u_still), g, h, mat), 0);
  EXPECT_EQ(gf::surface_shed_excess(cell(mat.Phi0, 0, 0), row, g, h, mat), 0);
  EXPECT_GT(gf::surface_shed_excess(cell(0.0, 0, 0), row, g, h, mat), 0);  // vacuum above
  EXPECT_EQ(gf::surface_shed_excess(skin, cell(mat.Phi0, 0, 0), g, h, mat), 0);
  EXPECT_EQ(gf::surface_shed_excess(skin, row, 0, h, mat), 0);  // no gravity along the face
  // The face flux: up, from the row into the skin, on the free-fall time of a cell, at most the cap.
  const Real v = std::sqrt(9.81 * h);
  EXPECT_DOUBLE_EQ(gf::face_surface_shed_flux(row, skin, g, h, mat, 1e30), still * v);    // row left, g < 0
  EXPECT_DOUBLE_EQ(gf::face_surface_shed_flux(skin, row, -g, h, mat, 1e30), -still * v);  // row right, g > 0
  EXPECT_DOUBLE_EQ(gf::face_surface_shed_flux(row, skin, g, h, mat, 0.1 * v), 0.1 * still * v);
}
