// The all-speed pressure step (flow.pressure = "implicit", src/physics/flow/flow_allspeed.hpp):
// the inverse EOS's slope, which faces the solve takes and the explicit faces' balance, the acoustic damping of backward Euler at large acoustic CFL, first-order
// convergence at CFL <= 1, rest of its discrete lithostatic state at 100x the explicit step, a
// settling bed, and the drum's cut cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "flow_test_util.hpp"
#include "kernels/allspeed.hpp"
#include "kernels/closures.hpp"
#include "kernels/eos_inverse.hpp"
#include "mesh/fields.hpp"

namespace {

using gf::test::build;
using gf::test::flow;

TEST(AllSpeedEos, SlopeMatchesDifferenceQuotientAndNeverIncreases) {
  const double Pm = 0.632, Phi0 = 0.56, T0 = 0.1;
  for (double T : {0.0, 1e-8, 1e-3, 0.1, 1.0}) {
    double last = 1e300;
    for (double p = 1e-6; p < 10; p *= 1.37) {
      const double d = gf::dPhi_dpressure(p, T, Pm, Phi0, T0);
      EXPECT_GT(d, 0.0);
      EXPECT_LE(d, last * (1 + 1e-12)) << "T = " << T << " p = " << p;  // concave Phi(p)
      last = d;
      const double h = 1e-5 * p;  // truncation ~ (h/p)^2, round-off ~ 1e-16 / (h/p): both far below 1e-5
      const double lo = gf::Phi_from_pressure(p - h, T, Pm, Phi0, T0, 0), hi = gf::Phi_from_pressure(p + h, T, Pm, Phi0, T0, 0);
      const bool branch_point = (lo - Phi0) * (hi - Phi0) <= 0;
      if (!branch_point) {
        EXPECT_NEAR(d, (hi - lo) / (2 * h), 1e-5 * d) << "T = " << T << " p = " << p;
      }
      EXPECT_LT(gf::Phi_from_pressure(p, T, Pm, Phi0, T0, 0), Pm);
    }
  }
}

// Acoustic energy sum (m'^2 + c^2 Phi'^2) of the linear wave about the uniform state.
double acoustic_energy(gf::Scene& s, double Phi_mean, double c2) {
  const auto Phi = gf::interior_to_host(s.state().grid, s.state().U, gf::flow::kPhi);
  const auto m = gf::interior_to_host(s.state().grid, s.state().U, gf::flow::kMx);
  double e = 0;
  for (size_t i = 0; i < Phi.size(); ++i) e += m[i] * m[i] + c2 * (Phi[i] - Phi_mean) * (Phi[i] - Phi_mean);
  return e;
}

// Backward Euler multiplies the acoustic energy of a mode by 1 / (1 + (c k dt)^2) per step (for the
// wave system solved with the new pressure, ../shared/ALLSPEED.md). The discrete wavenumber of the
// step's operators is within 1% of k for this mode.
// Which faces the pressure solve takes: both cells' sound unresolved by the step (acoustic CFL
// c dt / h >= 0.1, c^2 = dp/dPhi); a pressureless cell (p = T = 0 below Phi0) has no sound at all.
TEST(AllSpeedFaces, TheSolveTakesOnlyFacesWhoseSoundTheStepDoesNotResolve) {
  const double Pm = 0.632, Phi0 = 0.56, T0 = 0.1, h = 0.01;
  const double p = 0.3, T = 0;  // a cold packed bed
  const double a = gf::pressure_compliance(0.6, p, T, Pm, Phi0, T0);
  EXPECT_EQ(a, gf::dPhi_dpressure(p, T, Pm, Phi0, T0));
  const double c = 1 / std::sqrt(a);
  const auto takes = [&](double cfl_L, double cfl_R) {
    const double dt = 0.1 * h / c;  // acoustic CFL 0.1 at this dt, for a cell of the bed's sound speed
    return gf::pressure_solve_face(a / (cfl_L * cfl_L / 0.01), a / (cfl_R * cfl_R / 0.01), dt * dt / (h * h));
  };
  EXPECT_TRUE(takes(0.11, 5.0));
  EXPECT_FALSE(takes(0.09, 5.0));
  EXPECT_FALSE(takes(5.0, 0.09));
  const double free_cell = gf::pressure_compliance(0.3, 0, 0, Pm, Phi0, T0);
  EXPECT_FALSE(gf::pressure_solve_face(a, free_cell, 1e6));  // no step resolves "no sound" away
  EXPECT_LT(gf::pressure_compliance(0.3, 1e-3, 1e-2, Pm, Phi0, T0), 1e300);  // a hot dilute cell has sound
}

// A face outside the solve pushes its two cells against a face pressure: both pushes vanish in the
// discrete lithostatic balance p_L - p_R = |g| h (Phi_L + Phi_R) / 2; under an empty cell a dense
// one rests with half its weight at its centre, and a free surface pushes the empty side not at all.
TEST(AllSpeedFaces, ExplicitFacePushesVanishInTheDiscreteBalance) {
  const double g = -9.81, h = 0.004, PL = 0.61, PR = 0.6, pR = 0.2;
  const double pL = pR + 0.5 * std::fabs(g) * h * (PL + PR);
  const double pf = gf::explicit_face_pressure(PL, PR, pL, pR, g, h);
  EXPECT_NEAR(gf::explicit_face_push_left(PL, pL, pf, g, h), 0, 1e-14);
  EXPECT_NEAR(gf::explicit_face_push_right(PR, pR, pf, g, h), 0, 1e-14);
  const double p_top = 0.5 * std::fabs(g) * h * PL;  // a dense cell under vacuum
  const double pf0 = gf::explicit_face_pressure(PL, 0, p_top, 0, g, h);
  EXPECT_EQ(pf0, 0);
  EXPECT_NEAR(gf::explicit_face_push_left(PL, p_top, pf0, g, h), 0, 1e-14);
  EXPECT_EQ(gf::explicit_face_push_right(0, 0, pf0, g, h), 0);
  // Sideways (g_d = 0) against dust: the dense cell takes the whole push, the dust none.
  const double pf_side = gf::explicit_face_pressure(PL, 0.01, 0.3, 0, 0, h);
  EXPECT_EQ(pf_side, 0);
  EXPECT_EQ(gf::explicit_face_push_right(0.01, 0, pf_side, 0, h), 0);
  EXPECT_NEAR(gf::explicit_face_push_left(PL, 0.3, pf_side, 0, h), 0.3 / h, 1e-12);
}

TEST(AllSpeedAcoustic, LargeStepsAreStableAndDampLikeBackwardEuler) {
  for (const double acoustic_cfl : {10.0, 100.0}) {
    auto s = build("acoustic", {"flow.pressure=implicit"});
    auto& f = flow(*s);
    const gf::Material mat = f.setup().material;
    const double Phi = 0.3, T = 1.0;
    const double c2 = gf::sound_speed2(Phi, T, 0, mat), c = std::sqrt(c2);
    const gf::Grid g = s->state().grid;
    const double dt = acoustic_cfl * g.dx / c, k = 2 * M_PI / (g.nx * g.dx);
    const double factor = 1 / (1 + std::pow(c * k * dt, 2));
    const double m0 = s->diagnostics().total_mass;
    double e = acoustic_energy(*s, Phi, c2);
    for (int step = 0; step < 4; ++step) {
      s->advance(dt);
      ASSERT_FALSE(s->check_state()) << *s->check_state();
      const double e_next = acoustic_energy(*s, Phi, c2);
      EXPECT_LT(e_next, e) << "acoustic CFL " << acoustic_cfl << ", step " << step;  // monotone decay
      if (e > 1e-20 * c2) {  // above round-off of the 1e-6 wave
        std::printf("acoustic CFL %g step %d: energy ratio %.5f, backward Euler %.5f\n", acoustic_cfl, step,
                    e_next / e, factor);
        EXPECT_NEAR(e_next / e, factor, 0.05 * factor);
      }
      e = e_next;
    }
    EXPECT_NEAR(s->diagnostics().total_mass, m0, 1e-13 * m0);
  }
}

// At acoustic CFL 0.5 (dt refined with the grid) the implicit step converges to the exact wave at
// first order (backward Euler in time).
TEST(AllSpeedAcoustic, ConvergesToTheExactWaveAtAcousticCflBelowOne) {
  double e[3];
  const int n[3] = {32, 64, 128};
  for (int l = 0; l < 3; ++l) {
    auto s = build("acoustic", {"flow.pressure=implicit", "grid.nx=" + std::to_string(n[l])});
    const double c = std::sqrt(gf::sound_speed2(0.3, 1.0, 0, flow(*s).setup().material));
    const double dt = 0.5 * s->state().grid.dx / c;
    gf::RunControl ctl;
    ctl.t_end = 0.5262;
    ctl.dt_max = dt;
    ctl.write_output = false;
    ctl.progress = false;
    gf::run_scene(*s, ctl);
    e[l] = s->error_vs_exact()->l1;
  }
  for (int l = 1; l < 3; ++l) {
    const double order = std::log2(e[l - 1] / e[l]);
    std::printf("implicit acoustic N=%d L1=%.3e order=%.3f\n", n[l], e[l], order);
    EXPECT_GT(order, 0.8);
  }
}
// The settled bed under the implicit step: a skin at rest on a top row (free-surface face, outside the solve)
// is in balance once the row carries its half weight and the skin's whole weight: the row's push
// vanishes, and the skin's (B) is +w_skin / (2 h), which its top face's -w_skin / (2 h) (the upper
// half of its weight, against vacuum) cancels. A row with less still rests (it carries that at rest,
// as in the explicit scheme), one with more is pushed up. Moving (from 1% of a cell's free-fall
// speed on) the face is what it was: half the skin's weight on it (B = 0, so the skin falls), and
// closing in a contact.
TEST(AllSpeedFaces, ARestingSkinRestsOnTheRowThatCarriesIt) {
  const double g = -9.81, h = 0.005, Phi0 = 0.56, Ps = 0.02, Pr = 0.58;
  const double skin_w = std::fabs(g) * Ps * h, half_row = 0.5 * std::fabs(g) * Pr * h;
  const auto pushes = [&](double p_row, double u_skin, double& A, double& B) {
    const gf::CellPrim row{Pr, 0, 0, 0, 0.5, p_row}, skin{Ps, u_skin, 0, 0, 0.5, 0};
    A = 11;  // the contact's pushes, recognisable
    B = 13;
    gf::free_surface_pushes(row, skin, g, h, Phi0, A, B);
  };
  double A, B;
  for (double p_row : {half_row + skin_w, half_row}) {  // carried, and with room
    pushes(p_row, 0, A, B);
    EXPECT_NEAR(A, 0, 1e-13) << p_row;
    EXPECT_NEAR(B, 0.5 * skin_w / h, 1e-13) << p_row;
  }
  pushes(half_row + 2 * skin_w, 0, A, B);  // over-pressed: the row pushes up, the skin rests
  EXPECT_NEAR(A, skin_w / h, 1e-12);
  EXPECT_NEAR(B, 0.5 * skin_w / h, 1e-13);
  // Moving apart at 1% of sqrt(|g| h): half the skin's weight on the face, as for a contact.
  const double u_still = 0.01 * std::sqrt(std::fabs(g) * h);
  pushes(half_row + skin_w, u_still, A, B);
  EXPECT_NEAR(B, 0, 1e-13);
  // Closing in: the balance and the contact mixed at half that speed, the contact from it on.
  pushes(half_row + skin_w, -0.5 * u_still, A, B);
  EXPECT_GT(B, 0.5 * skin_w / h);
  EXPECT_LT(B, 13);
  pushes(half_row + skin_w, -u_still, A, B);
  EXPECT_EQ(A, 11);
  EXPECT_EQ(B, 13);
  // A dense cell over a dilute one (the dilute cell below) is no resting skin: the plain pushes.
  const gf::CellPrim dust{Ps, 0, 0, 0, 0.5, 0}, top{Pr, 0, 0, 0, 0.5, half_row};
  A = 11;
  B = 13;
  gf::free_surface_pushes(dust, top, g, h, Phi0, A, B);
  const double pf = gf::explicit_face_pressure(Ps, Pr, 0, half_row, g, h);
  EXPECT_EQ(A, gf::explicit_face_push_left(Ps, 0, pf, g, h));
  EXPECT_EQ(B, gf::explicit_face_push_right(Pr, half_row, pf, g, h));
}

// What sets the step: in the explicit scheme the sound speed of the floor row (the densest cells:
// the largest G), in the implicit one at rest only the round-off of the net acceleration.
TEST(AllSpeedLithostatic, StepLimitNamesTheFloorSoundExplicitAndNothingImplicitAtRest) {
  const std::vector<std::string> sets = {"initial.state=equilibrium"};
  auto e = build("lithostatic", sets);
  const double dt_explicit = e->stable_dt();
  const gf::StepLimit le = e->step_limit();
  EXPECT_EQ(le.reason, gf::StepReason::Sound);
  EXPECT_EQ(le.j, 0);
  EXPECT_GE(le.i, 0);
  std::vector<std::string> imp = sets;
  imp.push_back("flow.pressure=implicit");
  auto s = build("lithostatic", imp);
  EXPECT_GT(s->stable_dt(), 1e4 * dt_explicit);
  EXPECT_EQ(s->step_limit().reason, gf::StepReason::Acceleration);
}

// The discrete lithostatic state (flow_case.cpp; the explicit scheme's too) stays at rest at 100x
// the explicit step.
TEST(AllSpeedLithostatic, RestsAtAHundredTimesTheExplicitStep) {
  const std::vector<std::string> sets = {"initial.state=equilibrium"};
  const double dt_explicit = build("lithostatic", sets)->stable_dt();
  std::vector<std::string> imp = sets;
  imp.push_back("flow.pressure=implicit");
  auto s = build("lithostatic", imp);
  auto& f = flow(*s);
  const gf::Grid g = s->state().grid;
  const auto Phi0 = gf::interior_to_host(g, s->state().U, gf::flow::kPhi);
  const double dt = 100 * dt_explicit;
  ASSERT_GE(s->stable_dt(), dt);  // at rest the implicit step is not limited by the bed
  double umax = 0;
  for (int step = 0; step < 1000; ++step) {
    s->advance(dt);
    const double u = f.max_speed();
    umax = std::fmax(umax, u);
  }
  const auto Phi = gf::interior_to_host(g, s->state().U, gf::flow::kPhi);
  double dPhi = 0;
  for (size_t i = 0; i < Phi.size(); ++i) dPhi = std::fmax(dPhi, std::fabs(Phi[i] - Phi0[i]));
  std::printf("implicit lithostatic at dt = %.3e s (100x explicit): max |u| %.2e m/s, max |dPhi| %.2e over 1000 steps\n",
              dt, umax, dPhi);
  EXPECT_LE(umax, 1e-12);
  EXPECT_LE(dPhi, 1e-12);
}

// From a uniform bed out of balance the implicit step settles it within the bounds (the run loop
// checks 0 <= Phi < Phimax and T >= 0 after every step), conserving mass. As the top row sheds what
// it holds beyond its support (kernels/allspeed.hpp) the column under it rises for several seconds
// and then comes to rest (FlowSettledBed.ImplicitStepComesToRestEverywhereAtTheModelDefaults):
// checked at t = 8 s.
TEST(AllSpeedLithostatic, UniformBedSettlesWithinTheBounds) {
  auto s = build("lithostatic", {"flow.pressure=implicit", "initial.state=uniform"});
  auto& f = flow(*s);
  const double m0 = s->diagnostics().total_mass;
  gf::RunControl ctl;
  ctl.t_end = 8;
  ctl.write_output = false;
  ctl.progress = false;
  ctl.step_retries = 4;
  const gf::RunSummary r = gf::run_scene(*s, ctl);
  f.update_primitives();
  const gf::Grid g = s->state().grid;
  const auto Phi = gf::interior_to_host(g, f.primitives(), gf::flow::wPhi);
  const auto uy = gf::interior_to_host(g, f.primitives(), gf::flow::wUy);
  double bed_u = 0;
  for (size_t i = 0; i < Phi.size(); ++i)
    if (Phi[i] > 0.3) bed_u = std::fmax(bed_u, std::fabs(uy[i]));
  std::printf("implicit settling 4x32 to t = 8 s: %lld steps, %lld rejected, bed max |u_y| %.2e m/s, L1 %.3e\n",
              r.steps, r.rejected_steps, bed_u, s->error_vs_exact()->l1);
  EXPECT_NEAR(s->diagnostics().total_mass, m0, 1e-12 * m0);
  EXPECT_LT(bed_u, 1e-5);
}

// Dam break: the implicit deposit converges to the explicit one as the grid is refined. Column
// heights h(x) = sum_j Phi dy at t = 0.2 s on 32x16 and 64x32, each scheme against the explicit run
// on the same grid: the relative L1 gap must shrink at least at first order (a gap of the size of the
// explicit run's own grid error), and the front (where h falls below 10% of its maximum; the explicit
// front is converged to a cell) agrees within one cell on 64x32. The step follows the collapse (about
// 1 m/s), so the implicit scheme takes only a few times fewer steps here.
TEST(FlowDamBreak, ImplicitDepositConvergesToTheExplicitOneWithTheGrid) {
  struct Deposit {
    std::vector<double> h;
    double front = 0;
  };
  const auto deposit = [](const char* pressure, int nx) {
    auto s = build("dam-break", {std::string("flow.pressure=") + pressure, "grid.nx=" + std::to_string(nx),
                                 "grid.ny=" + std::to_string(nx / 2)});
    gf::test::run_to(*s, 0.2);
    const gf::Grid g = s->state().grid;
    const auto Phi = gf::interior_to_host(g, s->state().U, gf::flow::kPhi);
    Deposit d;
    d.h.assign(g.nx, 0.0);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) d.h[i] += Phi[size_t(j) * g.nx + i] * g.dy;
    const double hmax = *std::max_element(d.h.begin(), d.h.end());
    for (int i = 0; i < g.nx; ++i)
      if (d.h[i] > 0.1 * hmax) d.front = (i + 1) * g.dx;
    return d;
  };
  double gap[2], front_diff[2], dx[2];
  const int grids[2] = {32, 64};
  for (int l = 0; l < 2; ++l) {
    const Deposit e = deposit("explicit", grids[l]), im = deposit("implicit", grids[l]);
    double diff = 0, norm = 0;
    for (size_t i = 0; i < e.h.size(); ++i) {
      diff += std::fabs(im.h[i] - e.h[i]);
      norm += e.h[i];
    }
    gap[l] = diff / norm;
    front_diff[l] = im.front - e.front;
    dx[l] = 0.2 / grids[l];
    std::printf("dam break %dx%d at t = 0.2 s: deposit L1 implicit vs explicit %.4f, front %.4f vs %.4f m\n",
                grids[l], grids[l] / 2, gap[l], im.front, e.front);
  }
  EXPECT_GE(gap[0] / gap[1], 1.8) << "the implicit-explicit gap must shrink at first order with the grid";
  EXPECT_LE(std::fabs(front_diff[1]), dx[1] + 1e-12);
}

// The drum's cut cells: a short run of the tumbler keeps every bound (the run
// loop checks them after every step) and the mass and small mass to round-off.
TEST(AllSpeedDrum, TumblerRunsWithinTheBoundsAndConservesMass) {
  auto s = build("tumbler", {"flow.pressure=implicit", "grid.nx=16", "grid.ny=16"});
  const gf::Diagnostics d0 = s->diagnostics();
  gf::RunControl ctl;
  ctl.t_end = 0.5;
  ctl.write_output = false;
  ctl.progress = false;
  const gf::RunSummary r = gf::run_scene(*s, ctl);
  const gf::Diagnostics d = s->diagnostics();
  std::printf("implicit tumbler 16x16 to 0.5 s: %lld steps\n", r.steps);
  EXPECT_NEAR(d.total_mass, d0.total_mass, 1e-12 * d0.total_mass);
  EXPECT_NEAR(d.total_small, d0.total_small, 1e-12 * d0.total_small);
}

}  // namespace
