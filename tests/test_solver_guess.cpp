// Initial guesses of the implicit solves: the rate extrapolation is exact on rates linear in time,
// the tumbler's extrapolated start needs fewer CG iterations for a more accurate answer than the
// explicit start (at the default tolerance of each), and checkpoints carry the guesses' history so a
// restarted flow run is bitwise the unbroken one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "binary_runner.hpp"
#include "flow_test_util.hpp"
#include "physics/checkpoint.hpp"
#include "physics/flow/flow_scene.hpp"
#include "scenes/registry.hpp"
#include "solvers/rate_extrapolation.hpp"

namespace {

using gf::Real;
using Tumbler = gf::FlowScene<true>;

// One cell, two components; value of component c after add_guess from x* = 1.
Real guessed(const gf::RateExtrapolation& r, Real dt, int c) {
  gf::Array4 x("x", 2, 1, 1, 1);
  Kokkos::deep_copy(x, 1.0);
  r.add_guess(gf::Box{0, 1, 0, 1, 0, 1}, x, dt);
  auto h = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), x);
  return h(c, 0, 0, 0);
}

void record(gf::RateExtrapolation& r, Real r0, Real r1) {
  auto h = Kokkos::create_mirror_view(r.next_rate());
  h(0, 0, 0, 0) = r0;
  h(1, 0, 0, 0) = r1;
  Kokkos::deep_copy(r.next_rate(), h);
  r.commit();
}

}  // namespace

TEST(RateExtrapolation, NothingFirstThenTheLastRateThenLinearInTime) {
  gf::RateExtrapolation r("test", 2, 1, 1, 1);
  const Real dt = 0.25;
  EXPECT_EQ(guessed(r, dt, 0), 1.0);  // no history: the explicit state
  // Rates a + b t at t = 1, 2 (one step apart); the guess for t = 3 is x* + dt (a + 3 b) exactly.
  auto rate = [](Real t, int c) { return c == 0 ? 2 + 3 * t : -1 + 0.5 * t; };
  record(r, rate(1, 0), rate(1, 1));
  EXPECT_EQ(guessed(r, dt, 0), 1 + dt * rate(1, 0));
  record(r, rate(2, 0), rate(2, 1));
  for (int c = 0; c < 2; ++c) EXPECT_DOUBLE_EQ(guessed(r, dt, c), 1 + dt * rate(3, c)) << c;
  // A third rate replaces the oldest.
  record(r, rate(3, 0), rate(3, 1));
  for (int c = 0; c < 2; ++c) EXPECT_DOUBLE_EQ(guessed(r, dt, c), 1 + dt * rate(4, c)) << c;
}

TEST(RateExtrapolation, ForgottenHistoryIsNotReadEvenWhenItHeldNaN) {
  gf::RateExtrapolation r("test", 2, 1, 1, 1);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  record(r, nan, nan);  // a step that went bad, rolled back
  record(r, nan, nan);
  r.forget();
  EXPECT_EQ(guessed(r, 0.1, 0), 1.0);
  record(r, 4, 5);  // one good step after the rollback: the NaN rate is the "before" one now
  EXPECT_EQ(guessed(r, 0.1, 0), 1 + 0.1 * 4);
  EXPECT_EQ(guessed(r, 0.1, 1), 1 + 0.1 * 5);
}

namespace {

// The explicit pressure step (these tests measure its solves; cases/tumbler.toml takes the implicit one).
std::unique_ptr<gf::Scene> build_tumbler(std::vector<std::string> sets) {
  sets.push_back("flow.pressure=explicit");
  return gf::test::build("tumbler", sets);
}

std::vector<double> host_state(const gf::Scene& s) {
  auto h = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), s.state().U);
  return std::vector<double>(h.data(), h.data() + h.size());
}

struct GuessRun {
  double mean_iterations = 0;
  std::vector<double> U;        // at the end
  std::vector<double> U_early;  // after kEarlySteps
};

// Steps after which the accuracy of the solves is compared (see the test).
constexpr int kEarlySteps = 30;

// The 16x16 tumbler from t = 1 s (a flowing surface) for `steps` steps of the reference's sizes.
GuessRun run_from(const gf::Checkpoint& start, const std::vector<std::string>& sets, const std::vector<Real>& dts) {
  auto sp = build_tumbler(sets);
  gf::restore_checkpoint(*sp, start, "test");
  auto& s = dynamic_cast<Tumbler&>(*sp);
  GuessRun r;
  for (size_t n = 0; n < dts.size(); ++n) {
    s.advance(dts[n]);
    r.mean_iterations += s.last_stats().viscous_iterations;
    if (n + 1 == size_t(kEarlySteps)) r.U_early = host_state(s);
  }
  r.mean_iterations /= double(dts.size());
  r.U = host_state(s);
  return r;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t n = 0; n < a.size(); ++n) m = std::fmax(m, std::fabs(a[n] - b[n]));
  return m;
}

class SolverGuessTest : public gf::test::TempDirTest {
 protected:
  // The 16x16 tumbler at t = 1 s (a flowing surface), checkpointed (written and read back) once.
  static void SetUpTestSuite() {
    auto sp = build_tumbler(kGrid);
    while (sp->state().time < 1.0) sp->advance(sp->stable_dt());
    const auto path = gf::test::fs::temp_directory_path() / ("granflow_guess_start_" + std::to_string(::getpid()) + ".h5");
    gf::write_checkpoint(path.string(), *sp, gf::LoopState{}, "");
    start_ = gf::read_checkpoint(path.string());
    gf::test::fs::remove(path);
  }
  static void TearDownTestSuite() { start_.reset(); }
  static inline const std::vector<std::string> kGrid = {"grid.nx=16", "grid.ny=16"};
  static inline std::optional<gf::Checkpoint> start_;
};

}  // namespace

// What the default start buys, measured against a tight-tolerance reference on a flowing 16x16 drum:
// over 300 steps the extrapolated start at rtol 1e-9 takes fewer CG iterations than the explicit start
// at rtol 1e-8, and after 30 steps it is closer to the reference. Accuracy is compared at 30 steps
// because by 300 the flow itself has amplified any difference: the free surface's cells switch
// between rest treatments as they cross Phi0, and 1e-9 differences grow to 1e-5 either way.
TEST_F(SolverGuessTest, ExtrapolatedStartIsCheaperAndCloserToTheReference) {
  const std::vector<std::string>& grid = kGrid;
  const gf::Checkpoint& start = *start_;
  std::vector<Real> dts;
  {
    auto sp = build_tumbler(grid);
    gf::restore_checkpoint(*sp, start, "test");
    for (int n = 0; n < 300; ++n) {
      dts.push_back(sp->stable_dt());
      sp->advance(dts.back());
    }
  }
  auto with = [&](const char* guess, const char* rtol) {
    std::vector<std::string> s = grid;
    s.push_back(std::string("flow.solver_guess=") + guess);
    s.push_back(std::string("flow.solver_rtol=") + rtol);
    return s;
  };
  const GuessRun ref = run_from(start, with("explicit", "1e-12"), dts);
  const GuessRun expl = run_from(start, with("explicit", "1e-8"), dts);
  const GuessRun extr = run_from(start, with("extrapolated", "1e-9"), dts);
  const double e_expl = max_difference(expl.U_early, ref.U_early), e_extr = max_difference(extr.U_early, ref.U_early);
  std::printf("16x16 drum, 300 steps from t = 1 s: CG iterations per step %.1f (explicit, 1e-8) vs %.1f "
              "(extrapolated, 1e-9); max |U - U_ref| after %d steps %.2e vs %.2e, after 300 %.2e vs %.2e\n",
              expl.mean_iterations, extr.mean_iterations, kEarlySteps, e_expl, e_extr, max_difference(expl.U, ref.U),
              max_difference(extr.U, ref.U));
  EXPECT_LT(extr.mean_iterations, 0.75 * expl.mean_iterations);
  EXPECT_LT(e_extr, e_expl);
}

// A checkpoint holds the rates behind the next guesses: the restarted run is bitwise the unbroken
// one. Without them (restored with the memory dropped) it is not, though it agrees to the tolerance.
// After 200 steps from rest (the first, hardest solves past; a flowing drum is not needed and
// costs its spin-up).
class SolverMemoryTest : public gf::test::TempDirTest {};

namespace {

// The 16x16 tumbler with the overrides `sets`: checkpointed after 200 steps and continued 10, it is
// bitwise the unbroken run; restored with the memory dropped it differs, within the tolerance.
void expect_restart_is_bitwise(std::vector<std::string> sets, const std::string& dir) {
  sets.insert(sets.end(), {"grid.nx=16", "grid.ny=16"});
  auto unbroken = build_tumbler(sets);
  for (int n = 0; n < 200; ++n) unbroken->advance(unbroken->stable_dt());
  const std::string mid = dir + "/mid.h5";
  gf::write_checkpoint(mid, *unbroken, gf::LoopState{}, "");
  std::vector<Real> dts;
  for (int n = 0; n < 10; ++n) {
    dts.push_back(unbroken->stable_dt());
    unbroken->advance(dts.back());
  }
  const gf::Checkpoint c = gf::read_checkpoint(mid);
  EXPECT_EQ(c.memory.fields.size(), 4u);  // velocity and temperature rates, last and before
  auto continued = [&](const gf::Checkpoint& ck) {
    auto s = build_tumbler(sets);
    gf::restore_checkpoint(*s, ck, "test");
    for (const Real dt : dts) s->advance(dt);
    return host_state(*s);
  };
  const std::vector<double> a = host_state(*unbroken), b = continued(c);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  gf::Checkpoint forgetful = c;
  forgetful.memory = {};
  const std::vector<double> f = continued(forgetful);
  const double d = max_difference(a, f);
  std::printf("restart without the solver memory: max |U - U_unbroken| = %.2e\n", d);
  EXPECT_GT(d, 0);
  EXPECT_LT(d, 1e-6);
}

}  // namespace

TEST_F(SolverMemoryTest, RestartedFlowRunIsBitwiseTheUnbrokenOne) { expect_restart_is_bitwise({}, dir_.string()); }

// The shear-rate law's shear rates come from the state alone: a restart is bitwise too.
TEST_F(SolverMemoryTest, RestartedShearRateLawRunIsBitwiseTheUnbrokenOne) {
  expect_restart_is_bitwise({"segregation.law=shear_rate", "segregation.remixing=true"}, dir_.string());
}
