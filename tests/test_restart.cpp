// Checkpoints and restart through the real binary: a run split by --restart is bitwise the same as
// an unbroken run (state, snapshots, XDMF, history apart from wall time) on the same backend and
// thread count; a checkpoint holds what it claims.
#include <gtest/gtest.h>

#include <cstring>

#include "binary_runner.hpp"
#include "io/snapshot.hpp"
#include "physics/checkpoint.hpp"

namespace {

using namespace gf::test;

// Every line of history.csv without its wall_s column (the only one allowed to differ).
std::vector<std::string> history_without_wall(const fs::path& file) {
  std::istringstream in(read_text(file));
  std::vector<std::string> rows;
  std::string line;
  int wall_col = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cols.push_back(c);
    if (wall_col < 0)
      for (size_t n = 0; n < cols.size(); ++n)
        if (cols[n] == "wall_s") wall_col = int(n);
    std::string kept;
    for (size_t n = 0; n < cols.size(); ++n)
      if (int(n) != wall_col) kept += cols[n] + ",";
    rows.push_back(kept);
  }
  return rows;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_fields(const gf::io::Snapshot& a, const gf::io::Snapshot& b, const std::string& what) {
  EXPECT_EQ(a.time, b.time) << what;
  EXPECT_EQ(a.step, b.step) << what;
  ASSERT_EQ(a.fields.size(), b.fields.size()) << what;
  for (size_t n = 0; n < a.fields.size(); ++n) {
    EXPECT_EQ(a.fields[n].name, b.fields[n].name) << what;
    EXPECT_TRUE(bitwise_equal(a.fields[n].data, b.fields[n].data)) << what << ": field " << a.fields[n].name;
  }
}

class RestartTest : public TempDirTest {};

}  // namespace

TEST_F(RestartTest, SplitRunIsBitwiseIdenticalToUnbrokenRun) {
  const std::string c = write_case("adv.toml", small_advection_case());
  const std::vector<std::string> ck = {"--set", "output.checkpoint_interval=0.1"};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), ck.begin(), ck.end());
    return a;
  };
  // 40 steps of dt = 0.01 unbroken; 20 + 20 with a restart at t = 0.2 (an output time).
  const fs::path full = dir_ / "full", split = dir_ / "split";
  RunResult r = run_granflow(args({"run", c, "--out", full.string()}), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_granflow(args({"run", c, "--out", split.string(), "--set", "time.max_steps=20"}), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string checkpoint = (split / "adv_checkpoint.h5").string();
  EXPECT_EQ(gf::read_checkpoint(checkpoint).step, 20);
  EXPECT_EQ(gf::read_checkpoint(checkpoint).time, 0.2);
  r = run_granflow({"run", "--restart", checkpoint, "--set", "time.max_steps=-1"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("restarted at t = 0.2 s, step 20"), std::string::npos) << r.err;

  // The conserved state at the end, bitwise, and every snapshot's fields.
  const gf::Checkpoint a = gf::read_checkpoint((full / "adv_checkpoint.h5").string());
  const gf::Checkpoint b = gf::read_checkpoint(checkpoint);
  EXPECT_EQ(a.step, 40);
  EXPECT_EQ(b.step, 40);
  ASSERT_EQ(a.conserved.size(), 2u);
  for (size_t n = 0; n < a.conserved.size(); ++n)
    EXPECT_TRUE(bitwise_equal(a.conserved[n].data, b.conserved[n].data)) << a.conserved[n].name;
  for (int n = 0; n <= 8; ++n) {  // t = 0, 0.05, ..., 0.4
    char name[32];
    std::snprintf(name, sizeof name, "adv_%04d.h5", n);
    expect_same_fields(gf::io::read_snapshot((full / name).string()), gf::io::read_snapshot((split / name).string()),
                       name);
  }
  EXPECT_FALSE(fs::exists(split / "adv_0009.h5"));
  // The series and the history are continued, not restarted: the same documents.
  EXPECT_EQ(read_text(full / "adv.xdmf"), read_text(split / "adv.xdmf"));
  const auto ha = history_without_wall(full / "history.csv"), hb = history_without_wall(split / "history.csv");
  EXPECT_EQ(ha.size(), 10u);  // header + 9 snapshots
  EXPECT_EQ(ha, hb);
}

TEST_F(RestartTest, RestartAfterLaterOutputDropsItAndRegeneratesTheSameRun) {
  // A run that went on past its last checkpoint (as a killed one does): the restart truncates
  // history.csv to the checkpoint time and rewrites the later snapshots identically.
  const std::string c = write_case("adv.toml", small_advection_case());
  const fs::path out = dir_ / "out";
  RunResult r = run_granflow({"run", c, "--out", out.string(), "--set", "output.checkpoint_interval=0.15",
                              "--set", "time.max_steps=25"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A run killed after step 25 would have left the periodic checkpoint of t = 0.15 (step 15)
  // behind; put that one (from a run stopped at step 15) in place of the final one.
  const fs::path full = dir_ / "full";
  r = run_granflow({"run", c, "--out", full.string(), "--set", "output.checkpoint_interval=0.15",
                    "--set", "time.max_steps=15"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::copy_file(full / "adv_checkpoint.h5", out / "adv_checkpoint.h5", fs::copy_options::overwrite_existing);
  const auto rows_before = history_without_wall(out / "history.csv");
  ASSERT_EQ(rows_before.size(), 7u);  // header + t = 0, 0.05, ..., 0.25
  r = run_granflow({"run", "--restart", (out / "adv_checkpoint.h5").string(), "--set", "time.max_steps=25"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(history_without_wall(out / "history.csv"), rows_before);
  EXPECT_EQ(gf::read_checkpoint((out / "adv_checkpoint.h5").string()).step, 25);
}

TEST_F(RestartTest, CheckpointHoldsConservedStateLoopStateAndTheResolvedCase) {
  const std::string c = write_case("adv.toml", small_advection_case());
  const fs::path out = dir_ / "out";
  const RunResult r = run_granflow({"run", c, "--out", out.string(), "--set", "time.max_steps=3"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const gf::Checkpoint k = gf::read_checkpoint((out / "adv_checkpoint.h5").string());
  EXPECT_EQ(k.step, 3);
  EXPECT_EQ(k.grid.nx, 32);
  EXPECT_EQ(k.grid.ny, 16);
  ASSERT_EQ(k.conserved.size(), 2u);
  EXPECT_EQ(k.conserved[0].name, "Phi");
  EXPECT_EQ(k.conserved[1].name, "phi");
  // The conserved Phi equals the snapshot's Phi of the same step (the final one, index 1).
  const gf::io::Snapshot s = gf::io::read_snapshot((out / "adv_0001.h5").string());
  EXPECT_EQ(s.step, 3);
  EXPECT_TRUE(bitwise_equal(k.conserved[0].data, s.find("Phi")->data));
  EXPECT_EQ(k.loop.snapshot_index, 2);
  EXPECT_EQ(k.loop.last_written_step, 3);
  EXPECT_EQ(k.loop.next_output, 0.05);
  EXPECT_EQ(k.loop.initial.total_mass, 0.5);  // Phi_mean over the unit square: the sine parts cancel
  EXPECT_NE(k.case_toml.find("max_steps = 3"), std::string::npos) << k.case_toml;
  EXPECT_EQ(k.case_toml, read_text(out / "run.toml"));
}

TEST_F(RestartTest, RestartRejectsAChangedGridAndMissingCheckpointAsBadInput) {
  const std::string c = write_case("adv.toml", small_advection_case());
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_granflow({"run", c, "--out", out.string(), "--set", "time.max_steps=2"}, dir_).exit_code, 0);
  const std::string ck = (out / "adv_checkpoint.h5").string();
  const fs::path other = dir_ / "other";
  RunResult r = run_granflow({"run", "--restart", ck, "--set", "grid.nx=16", "--out", other.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("grid.nx is 16 in the case but 32 in the checkpoint"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(other));
  r = run_granflow({"run", "--restart", (dir_ / "nothing.h5").string(), "--out", other.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("nothing.h5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(other));
  // A snapshot is not a checkpoint.
  r = run_granflow({"run", "--restart", (out / "adv_0000.h5").string(), "--out", other.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not a granflow checkpoint"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(other));
}

TEST_F(RestartTest, FinishedRunContinuesToALaterEndTimeWithoutAZeroStep) {
  const std::string c = write_case("adv.toml", small_advection_case());
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_granflow({"run", c, "--out", out.string(), "--set", "time.t_end=0.2"}, dir_).exit_code, 0);
  const RunResult r =
      run_granflow({"run", "--restart", (out / "adv_checkpoint.h5").string(), "--set", "time.t_end=0.4"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const gf::Checkpoint k = gf::read_checkpoint((out / "adv_checkpoint.h5").string());
  EXPECT_EQ(k.step, 40);  // 20 + 20 steps of 0.01 s: no extra (zero-length) step at the seam
  EXPECT_NEAR(k.time, 0.4, 1e-12);
  // One snapshot per 0.05 s, each time once: rows 0, 0.05, ..., 0.4 strictly increasing.
  const auto rows = history_without_wall(out / "history.csv");
  ASSERT_EQ(rows.size(), 10u);
  double last = -1;
  for (size_t n = 1; n < rows.size(); ++n) {
    const double t = std::stod(rows[n]);
    EXPECT_GT(t, last) << rows[n];
    last = t;
  }
  EXPECT_TRUE(fs::exists(out / "adv_0008.h5"));
  EXPECT_FALSE(fs::exists(out / "adv_0009.h5"));
}

// Output off writes nothing at all: a case's periodic checkpoints go with it (the shipped tumbler
// checkpoints every 5 s; tests and benchmarks run it with output.enabled=false).
TEST_F(RestartTest, OutputOffWritesNoCheckpointEvenWithAnInterval) {
  const std::string c = write_case("adv.toml", small_advection_case());
  const fs::path out = dir_ / "off";
  const RunResult r = run_granflow({"run", c, "--out", out.string(), "--set", "output.checkpoint_interval=0.1",
                                    "--set", "output.enabled=false"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << "files written with output off";
}

// The implicit pressure step carries its pressure between steps (flow_allspeed.hpp): the checkpoint
// holds it, and a split run of a settling bed is bitwise the unbroken one.
TEST_F(RestartTest, ImplicitPressureSplitRunIsBitwiseIdenticalToUnbrokenRun) {
  const std::string c = std::string(GRANFLOW_SOURCE_DIR) + "/cases/lithostatic.toml";
  const std::vector<std::string> common = {"--set", "flow.pressure=implicit", "--set", "output.interval=0.1"};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };
  const fs::path full = dir_ / "full", split = dir_ / "split";
  RunResult r = run_granflow(args({"run", c, "--out", full.string(), "--set", "time.t_end=0.4"}), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_granflow(args({"run", c, "--out", split.string(), "--set", "time.t_end=0.2"}), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string checkpoint = (split / "lithostatic_checkpoint.h5").string();
  r = run_granflow({"run", "--restart", checkpoint, "--set", "time.t_end=0.4"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const gf::Checkpoint a = gf::read_checkpoint((full / "lithostatic_checkpoint.h5").string());
  const gf::Checkpoint b = gf::read_checkpoint(checkpoint);
  EXPECT_EQ(a.step, b.step);
  ASSERT_EQ(a.conserved.size(), b.conserved.size());
  for (size_t n = 0; n < a.conserved.size(); ++n)
    EXPECT_TRUE(bitwise_equal(a.conserved[n].data, b.conserved[n].data)) << a.conserved[n].name;
  EXPECT_EQ(history_without_wall(full / "history.csv"), history_without_wall(split / "history.csv"));
}
