// The stiff and extreme cases on the flow solver (the table is in tests/README.md). Each case
// is a case file plus --set overrides, stepped one step at a time through the run loop (so its dt
// rule is the one tested); after every step every interior cell is scanned: all conserved components
// finite, Phi >= 0, Phi < Phimax(c), Phi T >= 0 and, with segregation, 0 <= phi <= Phi (1 + 1e-14).
// At the end mass (and small-particle mass) must equal the initial one to 1e-12 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "physics/flow/flow_scene.hpp"
#include "physics/run_loop.hpp"
#include "scenes/registry.hpp"

namespace {

using gf::Real;
namespace fl = gf::flow;

struct Case {
  std::unique_ptr<gf::Scene> scene;
  gf::RunControl control;  // from the case file: t_end, dt_max, max_steps
};

Case load(const std::string& name, std::vector<std::string> sets) {
  sets.push_back("output.enabled=false");
  const gf::LoadedCase lc = gf::load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + name + ".toml", sets);
  Case c{lc.scene->build(lc.params), gf::run_control_from(lc.params, "")};
  c.control.progress = false;
  return c;
}

// First bad cell of a scan, described for the failure message ("" if none).
template <bool kSeg>
std::string first_violation(const gf::FlowScene<kSeg>& f) {
  f.update_primitives();
  const gf::Grid& g = f.state().grid;
  auto U = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), f.state().U);
  auto W = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), f.primitives());
  const gf::Material mat = f.setup().material;
  for (int j = g.ng; j < g.ng + g.ny; ++j)
    for (int i = g.ng; i < g.ng + g.nx; ++i) {
      const Real Phi = U(fl::kPhi, 0, j, i), PT = U(fl::kPT, 0, j, i), c = W(fl::wC, 0, j, i);
      const Real Pm = gf::phimax(c, mat.packing);
      std::string what;
      for (int v = 0; v < gf::FlowScene<kSeg>::NV; ++v)
        if (!std::isfinite(U(v, 0, j, i))) what += " U[" + std::to_string(v) + "] not finite;";
      if (!(Phi >= 0)) what += " Phi < 0;";
      if (!(Phi < Pm)) what += " Phi >= Phimax(c);";
      if (!(PT >= 0)) what += " Phi T < 0;";
      Real phi = 0;
      if constexpr (kSeg) {
        phi = U(fl::kSmall, 0, j, i);
        if (!(phi >= 0)) what += " phi < 0;";
        if (!(phi <= Phi * (1 + 1e-14))) what += " phi > Phi;";
      }
      if (!what.empty()) {
        std::ostringstream o;
        o.precision(17);
        o << "cell (i, j) = (" << i - g.ng << ", " << j - g.ng << "):" << what << " Phi = " << Phi << " Phimax = " << Pm
          << " Phi T = " << PT << " phi = " << phi;
        return o.str();
      }
    }
  return "";
}

// Number of interior cells breaking a bound (on the device; the message comes from the host scan).
template <bool kSeg>
int count_violations(const gf::FlowScene<kSeg>& f) {
  f.update_primitives();
  const gf::Array4 U = f.state().U, W = f.primitives();
  const gf::Material mat = f.setup().material;
  int bad = 0;
  gf::par_reduce("extreme_scan_bounds", f.state().grid.interior(), KOKKOS_LAMBDA(int k, int j, int i, int& n) {
    bool ok = true;
    for (int v = 0; v < gf::FlowScene<kSeg>::NV; ++v) ok = ok && kmath::isfinite(U(v, k, j, i));
    const Real Phi = U(fl::kPhi, k, j, i);
    ok = ok && Phi >= 0 && Phi < gf::phimax(W(fl::wC, k, j, i), mat.packing) && U(fl::kPT, k, j, i) >= 0;
    if constexpr (kSeg) {
      const Real phi = U(fl::kSmall, k, j, i);
      ok = ok && phi >= 0 && phi <= Phi * (1 + 1e-14);
    }
    if (!ok) ++n;
  }, Kokkos::Sum<int>(bad));
  return bad;
}

struct RunRecord {
  long long steps = 0;
  std::vector<double> dt, stable;  // step taken and the scheme's stable step before it
  gf::Diagnostics first, last;
  double min_gap = 1;              // smallest 1 - Phi/Phimax(c) seen in any cell at any step
};

template <bool kSeg>
double min_packing_gap(const gf::FlowScene<kSeg>& f) {
  f.update_primitives();
  const gf::Array4 W = f.primitives();
  const gf::Material mat = f.setup().material;
  double gap = 1;
  gf::par_reduce("extreme_min_gap", f.state().grid.interior(), KOKKOS_LAMBDA(int k, int j, int i, double& r) {
    r = gf::min2(r, 1 - W(fl::wPhi, k, j, i) / gf::phimax(W(fl::wC, k, j, i), mat.packing));
  }, Kokkos::Min<double>(gap));
  return gap;
}

// Runs the case to its t_end (or max_steps) one run-loop step at a time, scanning bounds after each;
// per_step(f) runs after each scan for case-specific checks.
template <bool kSeg, class PerStep>
RunRecord run_checked(Case& c, long long max_steps, const PerStep& per_step) {
  auto& f = dynamic_cast<gf::FlowScene<kSeg>&>(*c.scene);
  RunRecord r;
  r.first = f.diagnostics();
  EXPECT_EQ(count_violations(f), 0) << "initial state: " << first_violation(f);
  gf::RunControl one = c.control;
  const double eps_t = 1e-12 * c.control.t_end;
  while (f.state().time < c.control.t_end - eps_t && r.steps < max_steps) {
    const double stable = f.stable_dt(), t0 = f.state().time;
    one.max_steps = f.state().step + 1;  // max_steps counts from the run's start: one more step
    gf::run_scene(f, one);
    r.stable.push_back(stable);
    r.dt.push_back(f.state().time - t0);
    ++r.steps;
    if (count_violations(f) != 0) {
      ADD_FAILURE() << "step " << r.steps << ", t = " << f.state().time << ": " << first_violation(f);
      break;
    }
    r.min_gap = std::min(r.min_gap, min_packing_gap(f));
    per_step(f);
  }
  r.last = f.diagnostics();
  EXPECT_GT(r.steps, 0);
  EXPECT_NEAR(r.last.total_mass, r.first.total_mass, 1e-12 * r.first.total_mass);
  if constexpr (kSeg) {
    EXPECT_NEAR(r.last.total_small, r.first.total_small, 1e-12 * r.first.total_small);
  }
  return r;
}

template <bool kSeg>
RunRecord run_checked(Case& c, long long max_steps) {
  return run_checked<kSeg>(c, max_steps, [](const gf::FlowScene<kSeg>&) {});
}

// Interior component v of U on the host, (j, i) order.
std::vector<double> field(const gf::Scene& s, int v) { return gf::interior_to_host(s.state().grid, s.state().U, v); }

}  // namespace

// ---- packing pressed to its limit ----

namespace {
// Phimax - Phi in the floor cell (constant packing: Phimax does not depend on c).
double floor_gap(Case& c) {
  const gf::Material mat = dynamic_cast<gf::FlowScene<false>&>(*c.scene).setup().material;
  return gf::phimax(0, mat.packing) - field(*c.scene, fl::kPhi)[0];
}
}  // namespace

// 100 g on a 0.1 m deep bed: p at the floor ~ 60 m^2/s^2, where the lithostatic gap
// Phimax - Phi = T0 (Phimax - Phi0) / (T0 + p/Phimax) is ~ 8e-5 (G ~ 8e3, c_s ~ 900 m/s).
TEST(Extreme, PackingPressedToItsLimitInADeepBedUnderStrongGravity) {
  // From a uniform bed 2e-3 below Phimax: the bed falls onto the floor and is pressed to the limit.
  Case c = load("lithostatic", {"flow.gravity=[0.0, -981.0]", "initial.bed_height=1.0", "grid.ny=16",
                                "initial.Phi=0.630"});
  const double gap0 = floor_gap(c);
  const RunRecord r = run_checked<false>(c, 300);
  const double gap = floor_gap(c);
  std::printf("packing limit (uniform start): floor Phimax - Phi %.3e -> %.3e, min gap 1 - Phi/Phimax seen %.3e, "
              "dt %.3e -> %.3e s\n", gap0, gap, r.min_gap, r.dt.front(), r.dt.back());
  EXPECT_EQ(r.steps, 300);
  EXPECT_LT(gap, 1e-3);
  EXPECT_GT(r.min_gap, 0.0);
}

TEST(Extreme, PackingHeldAtItsLimitInTheDiscreteEquilibriumUnderStrongGravity) {
  Case c = load("lithostatic", {"flow.gravity=[0.0, -981.0]", "initial.bed_height=1.0", "grid.ny=16",
                                "initial.state=equilibrium"});
  const double gap0 = floor_gap(c);
  const RunRecord r = run_checked<false>(c, 300);
  std::printf("packing limit (equilibrium): floor Phimax - Phi %.3e, max speed after 300 steps %.3e m/s\n", gap0,
              dynamic_cast<gf::FlowScene<false>&>(*c.scene).max_speed());
  EXPECT_LT(gap0, 1e-3);
  EXPECT_NEAR(floor_gap(c), gap0, 1e-12);
  EXPECT_LT(dynamic_cast<gf::FlowScene<false>&>(*c.scene).max_speed(), 1e-9);
}

// ---- temperature: exactly zero, and decades apart across one face ----

TEST(Extreme, FullyStaticDenseBedWithTExactlyZeroStaysExactlyUnchanged) {
  // No gravity, uniform Phi above Phi0, T = 0 in every cell: nothing may move or heat, bit for bit.
  Case c = load("temperature-spot", {"initial.T=0", "initial.T_spot=0"});
  const std::vector<double> Phi0 = field(*c.scene, fl::kPhi);
  const RunRecord r = run_checked<false>(c, 200);
  EXPECT_GT(r.steps, 0);
  EXPECT_EQ(field(*c.scene, fl::kPhi), Phi0);
  for (int v : {fl::kMx, fl::kMy, fl::kPT})
    for (double x : field(*c.scene, v)) ASSERT_EQ(x, 0.0) << "component " << v;
}

TEST(Extreme, BedSettlingFromTExactlyZeroEverywhere) {
  // A uniform bed under gravity is not in equilibrium: it starts moving from T = 0 (yield viscosity at
  // the T floor) and heats itself.
  Case c = load("lithostatic", {"initial.T=0", "grid.ny=8"});
  ASSERT_EQ(c.scene->diagnostics().max_T, 0.0);
  const RunRecord r = run_checked<false>(c, 150);
  std::printf("settling from T = 0: max T after %lld steps %.3e, kinetic energy %.3e\n", r.steps, r.last.max_T,
              r.last.kinetic_energy);
  EXPECT_GT(r.last.max_T, 0.0);
}

TEST(Extreme, ColdCellAmongHotOnes) {
  Case c = load("temperature-spot", {});  // T = 1 around one cell at T = 1e-12
  const RunRecord r = run_checked<false>(c, 300);
  std::printf("cold cell among hot: %lld steps, max T %.3e, dt %.3e s\n", r.steps, r.last.max_T, r.dt.back());
  EXPECT_GT(r.steps, 10);
}

TEST(Extreme, HotCellAmongColdOnes) {
  Case c = load("temperature-spot", {"initial.T=1e-12", "initial.T_spot=1"});
  const RunRecord r = run_checked<false>(c, 300);
  std::printf("hot cell among cold: %lld steps, max T %.3e, dt %.3e s\n", r.steps, r.last.max_T, r.dt.back());
  EXPECT_GT(r.steps, 10);
}

// ---- vacuum ----

TEST(Extreme, SingleFilledCellInVacuum) {
  Case c = load("single-cell", {});
  const RunRecord r = run_checked<false>(c, 300);
  int filled = 0;
  for (double P : field(*c.scene, fl::kPhi)) filled += P > 1e-6;
  std::printf("single cell: %lld steps to t = %.3e s, %d cells with Phi > 1e-6 at the end\n", r.steps,
              c.scene->state().time, filled);
  EXPECT_GT(filled, 1);  // it spread
}

TEST(Extreme, ColumnCollapsingIntoAnEmptyDomainWithSegregation) {
  Case c = load("dam-break", {"initial.bed_height=1.0", "initial.T=1e-3", "segregation.enabled=true"});
  const RunRecord r = run_checked<true>(c, 150);
  std::printf("column collapse: %lld steps to t = %.3e s, kinetic energy %.3e\n", r.steps, c.scene->state().time,
              r.last.kinetic_energy);
  EXPECT_GT(r.last.kinetic_energy, 0.0);
}

TEST(Extreme, BedFallingFreelyAndLanding) {
  // Pressureless (Phi = 0.55 < Phi0, T = 0) until it lands at ~1 m/s after 0.1 s.
  Case c = load("falling-bed", {"grid.ny=16", "time.t_end=0.13"});
  const RunRecord r = run_checked<false>(c, 1000);
  const std::vector<double> Phi = field(*c.scene, fl::kPhi);
  std::printf("falling bed: %lld steps to t = %.3e s, floor Phi %.4f, min gap seen %.3e, first dt %.3e s\n", r.steps,
              c.scene->state().time, Phi[0], r.min_gap, r.dt.front());
  EXPECT_NEAR(c.scene->state().time, 0.13, 1e-12);
  EXPECT_GT(Phi[0], 0.56);  // it landed and was pressed above Phi0 at the floor
  // At rest, pressureless, the bed has no wave speed: the first step is limited by gravity alone,
  // dt^2 |g| / dy = cfl.
  EXPECT_NEAR(r.dt.front(), std::sqrt(0.4 * (0.1 / 16) / 9.81), 1e-12);
}

// The inviscid pressureless bed falls, lands and is compressed with every bound held at every step,
// without any step retry (retries are off, so a bound broken once fails the test).
TEST(Extreme, InviscidPressurelessBedFallingAndLanding) {
  Case c = load("falling-bed", {"flow.viscous=false", "time.step_retries=0"});
  run_checked<false>(c, 1000);
}

TEST(Extreme, PressurelessBlockMovingUniformlyIsNotHeatedAtItsFreeSurfaces) {
  // No gravity: a block moving at 0.5 m/s through vacuum keeps its velocity, and its free surfaces
  // carry no shear. Differencing against the vacuum's u = 0 would heat the edge rows towards
  // T_eq = 3 eta0 S2 / (2 eps0) ~ 4e-2 m^2/s^2 (S2 = 2 (0.5 m/s / 2 dy)^2); what is left is rounding
  // of u = (Phi u)/Phi in the front cells, whose square heats to far below 1e-20.
  Case c = load("falling-bed", {"flow.gravity=[0.0, 0.0]", "initial.velocity=[0.0, -0.5]", "time.t_end=0.04"});
  double max_T = 0, max_du = 0;
  const RunRecord r = run_checked<false>(c, 200, [&](const gf::FlowScene<false>& f) {
    const std::vector<double> Phi = field(f, fl::kPhi), My = field(f, fl::kMy), PT = field(f, fl::kPT);
    for (size_t n = 0; n < Phi.size(); ++n)
      if (Phi[n] > f.setup().Phi_vacuum) {
        max_T = std::max(max_T, PT[n] / Phi[n]);
        max_du = std::max(max_du, std::abs(My[n] / Phi[n] + 0.5));
      }
  });
  std::printf("moving block: %lld steps, max T %.3e, max |u_y + 0.5| %.3e\n", r.steps, max_T, max_du);
  EXPECT_NEAR(c.scene->state().time, 0.04, 1e-12);
  EXPECT_LT(max_T, 1e-20);
  EXPECT_LT(max_du, 1e-9);
}

// ---- pure phases, a sharp c jump, strong segregation ----

// phi = 0 (c = 0) and phi = Phi (c = 1) must hold bit for bit: the phi flux is the mass flux times
// the upwind c, and a pure phase carries no segregation flux.
void expect_pure_phase_exact(double c0, const std::string& pressure = "explicit") {
  Case c = load("segregation-packing", {"initial.c=" + std::to_string(c0), "grid.ny=16", "flow.pressure=" + pressure});
  std::string first;  // first cell (and step) where the phase is no longer pure
  double worst = 0;
  run_checked<true>(c, 200, [&](const gf::FlowScene<true>& f) {
    const std::vector<double> Phi = field(f, fl::kPhi), phi = field(f, fl::kSmall);
    for (size_t n = 0; n < Phi.size(); ++n) {
      const double expected = c0 == 0 ? 0.0 : Phi[n];
      worst = std::max(worst, std::abs(phi[n] - expected));
      if (phi[n] != expected && first.empty()) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "step %lld, cell %zu: Phi = %.17g, phi = %.17g", f.state().step, n, Phi[n], phi[n]);
        first = buf;
      }
    }
  });
  EXPECT_TRUE(first.empty()) << "c = " << c0 << " not kept exactly; first at " << first << "; max |phi - c Phi| " << worst;
}

TEST(Extreme, PurePhaseOfLargeParticlesStaysExactlyPure) { expect_pure_phase_exact(0.0); }

TEST(Extreme, PurePhaseOfSmallParticlesStaysExactlyPure) { expect_pure_phase_exact(1.0); }

void expect_small_particles_sink_through_the_jump(const std::string& pressure) {
  Case c = load("c-jump", {"flow.pressure=" + pressure});
  const RunRecord r = run_checked<true>(c, 300);
  // Small particles (c = 1 above row 12 of 32) have sunk through the jump into the large ones below.
  const std::vector<double> phi = field(*c.scene, fl::kSmall);
  double below = 0;
  for (int n = 0; n < 12 * 4; ++n) below += phi[n];
  std::printf("c jump (%s pressure): %lld steps to t = %.3e s, min gap %.3e, small mass below the jump %.3e of %.3e\n",
              pressure.c_str(), r.steps, c.scene->state().time, r.min_gap, below,
              r.last.total_small / c.scene->state().grid.cell_volume());
  EXPECT_GT(below, 0.0);
}

TEST(Extreme, SharpJumpOfTheSmallParticleShare) { expect_small_particles_sink_through_the_jump("explicit"); }

// The implicit pressure step moves phi with the same mass flux as Phi plus the Godunov segregation
// flux: pure phases stay pure bit for bit, the jump keeps 0 <= phi <= Phi, small mass to round-off.
TEST(Extreme, ImplicitPressurePurePhasesStayExactlyPure) {
  expect_pure_phase_exact(0.0, "implicit");
  expect_pure_phase_exact(1.0, "implicit");
}

TEST(Extreme, ImplicitPressureSharpJumpOfTheSmallParticleShare) { expect_small_particles_sink_through_the_jump("implicit"); }

// The implicit step's segregation takes substeps of its own CFL: at 100x S0 several per step, with
// 0 <= phi <= Phi after every step and the small mass kept (run_checked).
TEST(Extreme, ImplicitPressureSegregationHundredTimesTheDefaultStrength) {
  Case c = load("segregation-packing", {"segregation.S0=150", "grid.ny=16", "flow.pressure=implicit"});
  double most_substeps = 0;
  const RunRecord r = run_checked<true>(c, 300, [&](const gf::FlowScene<true>& f) {
    const auto names = f.extra_columns();
    const auto values = f.extra_values();
    for (std::size_t n = 0; n < names.size(); ++n)
      if (names[n] == "segregation_substeps") most_substeps = std::max(most_substeps, values[n]);
  });
  std::printf("S0 x100, implicit pressure: %lld steps to t = %.3e s, dt %.3e s, up to %g segregation substeps\n",
              r.steps, c.scene->state().time, r.dt.back(), most_substeps);
  EXPECT_GT(most_substeps, 1.0);
}

TEST(Extreme, SegregationHundredTimesTheDefaultStrength) {
  Case c = load("segregation-packing", {"segregation.S0=150", "grid.ny=16"});
  const RunRecord r = run_checked<true>(c, 300);
  std::printf("S0 x100: %lld steps to t = %.3e s, dt %.3e s\n", r.steps, c.scene->state().time, r.dt.back());
}

// ---- grids very coarse and very fine relative to the bed ----

TEST(Extreme, VeryCoarseGridEightByEight) {
  Case c = load("dam-break", {"grid.nx=8", "grid.ny=8"});
  const RunRecord r = run_checked<false>(c, 300);
  std::printf("8x8 dam break: %lld steps to t = %.3e s\n", r.steps, c.scene->state().time);
}

TEST(Extreme, VeryFineCellsRelativeToTheBed) {
  // 8 x 128 square cells of 0.78 mm (half the grain diameter), 96 rows in the bed.
  Case c = load("lithostatic", {"grid.nx=8", "grid.ny=128", "grid.lx=0.00625"});
  const RunRecord r = run_checked<false>(c, 80);
  std::printf("fine cells: %lld steps to t = %.3e s\n", r.steps, c.scene->state().time);
}

// ---- the time step request ----

TEST(Extreme, TimeStepFarAboveTheStableOneIsLimitedToTheStableStep) {
  Case c = load("dam-break", {"time.dt_max=1e3", "time.t_end=10", "grid.nx=16", "grid.ny=8"});
  const RunRecord r = run_checked<false>(c, 150);
  ASSERT_EQ(r.steps, 150);
  for (size_t n = 0; n < r.dt.size(); ++n) ASSERT_NEAR(r.dt[n], r.stable[n], 1e-9 * r.stable[n]) << "step " << n;
}

TEST(Extreme, TimeStepBelowTheStableOneIsObeyed) {
  Case c = load("dam-break", {"time.dt_max=1e-5", "time.t_end=10", "grid.nx=16", "grid.ny=8"});
  const RunRecord r = run_checked<false>(c, 150);
  ASSERT_EQ(r.steps, 150);
  for (size_t n = 0; n < r.dt.size(); ++n) {
    ASSERT_LT(1e-5, r.stable[n]) << "step " << n;
    ASSERT_NEAR(r.dt[n], 1e-5, 1e-9 * 1e-5) << "step " << n;
  }
}

// ---- the implicit pressure step (flow.pressure = "implicit") on the same extremes ----

// The inviscid pressureless bed falls, lands and is compressed with every bound
// held at every step, without retries, at the step the flow sets (no sound speed in it).
TEST(Extreme, ImplicitPressureInviscidBedFallingAndLanding) {
  Case c = load("falling-bed", {"flow.viscous=false", "time.step_retries=0", "flow.pressure=implicit"});
  const RunRecord r = run_checked<false>(c, 1000);
  const std::vector<double> Phi = field(*c.scene, fl::kPhi);
  std::printf("implicit falling bed: %lld steps to t = %.3e s, floor Phi %.4f, min gap %.3e\n", r.steps,
              c.scene->state().time, Phi[0], r.min_gap);
  EXPECT_NEAR(c.scene->state().time, 0.2, 1e-12);
  EXPECT_GT(Phi[0], 0.56);  // landed and pressed above Phi0 at the floor
}

// A deep bed under 100 g pressed against the floor (p ~ 60 m^2/s^2, lithostatic gap ~ 8e-5): Phi
// stays below Phimax, p finite, mass to round-off, at steps far above the acoustic one (c_s ~ 900 m/s).
TEST(Extreme, ImplicitPressurePackingPressedToItsLimitInADeepBed) {
  Case c = load("lithostatic", {"flow.gravity=[0.0, -981.0]", "initial.bed_height=1.0", "grid.ny=16",
                                "initial.Phi=0.630", "flow.pressure=implicit", "time.step_retries=0"});
  const RunRecord r = run_checked<false>(c, 300);
  auto& f = dynamic_cast<gf::FlowScene<false>&>(*c.scene);
  f.update_primitives();
  const std::vector<double> p = gf::interior_to_host(f.state().grid, f.primitives(), fl::wP);
  double pmax = 0;
  for (double v : p) pmax = std::max(pmax, v);
  const double acoustic_dt = 0.4 * (0.1 / 16) / 900;
  std::printf("implicit packing limit: floor gap %.3e, min gap seen %.3e, p max %.3e, dt %.3e -> %.3e s (acoustic ~%.1e)\n",
              floor_gap(c), r.min_gap, pmax, r.dt.front(), r.dt.back(), acoustic_dt);
  EXPECT_GT(r.min_gap, 0.0);
  EXPECT_TRUE(std::isfinite(pmax));
  EXPECT_LT(floor_gap(c), 1e-3);
  EXPECT_GT(r.dt.back(), 10 * acoustic_dt);
}
