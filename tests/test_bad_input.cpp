// Bad input through the real binary: every kind of mistake exits with code 2 and a message naming
// the key and its position, before any work: the output folder is never created. Output folder
// problems (not a folder, disk full) exit with code 1, name the path and keep earlier snapshots.
#include <gtest/gtest.h>

#include "binary_runner.hpp"
#include "io/snapshot.hpp"

namespace {

using namespace gf::test;

struct BadCase {
  const char* what;
  std::string toml;                // the case file (line numbers below count from 1)
  std::vector<std::string> sets;   // --set overrides
  std::vector<std::string> expect; // parts of the message
};

const std::string kHead = "[case]\nscene = \"advection\"\n";  // lines 1-2

std::vector<BadCase> bad_cases() {
  return {
      {"TOML syntax", kHead + "[grid]\nnx = = 3\n", {}, {"case.toml:4:", "syntax error"}},
      {"unknown key", kHead + "[grid]\nnxx = 32\n", {}, {"case.toml:4:1", "grid.nxx", "unknown key", "grid.nx"}},
      {"wrong type", kHead + "[grid]\nnx = \"big\"\n", {}, {"case.toml:4:", "grid.nx", "integer"}},
      {"negative length", kHead + "[grid]\nlx = -1.0\n", {}, {"case.toml:4:", "grid.lx", "> 0.0"}},
      {"zero end time", kHead + "[time]\nt_end = 0.0\n", {}, {"case.toml:4:", "time.t_end", "> 0.0"}},
      {"CFL above 1", kHead + "[time]\ncfl = 1.5\n", {}, {"case.toml:4:", "time.cfl"}},
      {"volume fraction above 1", kHead + "[advection]\nPhi_mean = 1.5\n", {},
       {"case.toml:4:", "advection.Phi_mean", "[0.0, 1.0]"}},
      {"Phi reaching its maximum", kHead + "[advection]\nPhi_mean = 0.95\nPhi_amp = 0.1\n", {},
       {"case.toml:5:", "advection.Phi_amp", "[0, 1)"}},
      {"contradictory: phi above Phi", kHead + "[advection]\nphi_mean = 0.45\n", {},
       {"advection.phi_amp", "phi must stay within [0, Phi]"}},
      {"wrong list length", kHead + "[advection]\nvelocity = [1.0]\n", {}, {"case.toml:4:", "advection.velocity"}},
      {"table defined twice", kHead + "[grid]\nnx = 32\n[grid]\nny = 8\n", {}, {"case.toml:5:", "grid"}},
      {"unknown scene", "[case]\nscene = \"drum\"\n", {}, {"case.scene", "unknown scene 'drum'"}},
      {"bad --set value", kHead, {"grid.nx=abc"}, {"--set #1 (grid.nx=abc)", "grid.nx"}},
      {"--set of an unknown key", kHead, {"grid.nxx=4"}, {"--set #1", "grid.nxx", "unknown key"}},
      {"malformed --set", kHead, {"grid.nx"}, {"--set #1"}},
      {"non-ASCII text", kHead + "[case]\nname = \"caf\xc3\xa9\"\n", {}, {"case.toml"}},
  };
}

class BadInputTest : public TempDirTest {};

}  // namespace

TEST_F(BadInputTest, EveryKindOfMistakeExitsWithCode2NamingKeyAndPosition) {
  const fs::path out = dir_ / "out";
  for (const BadCase& b : bad_cases()) {
    const std::string file = write_case("case.toml", b.toml);
    std::vector<std::string> args = {"run", file, "--out", out.string()};
    for (const auto& s : b.sets) args.insert(args.end(), {"--set", s});
    const RunResult r = run_granflow(args, dir_);
    EXPECT_EQ(r.exit_code, 2) << b.what << ": " << r.err;
    for (const std::string& part : b.expect)
      EXPECT_NE(r.err.find(part), std::string::npos) << b.what << ": expected '" << part << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << b.what << ": the output folder was created";
  }
}

TEST_F(BadInputTest, CommandLineMistakesExitWithCode2) {
  const fs::path out = dir_ / "out";
  const std::string file = write_case("case.toml", small_advection_case());
  const std::vector<std::vector<std::string>> cases = {
      {"run", "--out", out.string()},                                        // neither case nor --restart
      {"run", file, "--restart", (dir_ / "x.h5").string(), "--out", out.string()},  // both
      {"run", (dir_ / "missing.toml").string(), "--out", out.string()},      // no such case file
      {"run", file, "--no-such-option"},
  };
  for (const auto& args : cases) {
    const RunResult r = run_granflow(args, dir_);
    EXPECT_EQ(r.exit_code, 2) << args[1] << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(out));
  }
}

// --help is granflow's (Kokkos' own two pages of options stay behind --kokkos-help), and a Kokkos
// flag still reaches Kokkos without CLI11 calling it unknown.
TEST_F(BadInputTest, HelpIsGranflowsAndKokkosFlagsStillWork) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--help"}, {"run", "--help"}}) {
    const RunResult r = run_granflow(args, dir_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("granflow"), std::string::npos) << r.out;
    EXPECT_EQ((r.out + r.err).find("kokkos-threads"), std::string::npos) << "Kokkos' help printed";
  }
  const RunResult r = run_granflow({"--kokkos-disable-warnings", "info"}, dir_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(BadInputTest, OutputPathThatIsNotAFolderExitsWithCode1) {
  const fs::path file = dir_ / "plain_file";
  std::ofstream(file) << "x";
  const std::string c = write_case("case.toml", small_advection_case());
  for (const fs::path& out : {file, file / "out"}) {
    const RunResult r = run_granflow({"run", c, "--out", out.string()}, dir_);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("output folder '" + out.string() + "'"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_text(file), "x");
}

TEST_F(BadInputTest, DiskFullMidRunExitsWithCode1AndKeepsEarlierSnapshots) {
  // The third snapshot's temporary file is /dev/full: every write to it fails with ENOSPC.
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / "adv_0002.h5.tmp");
  const std::string c = write_case("case.toml", small_advection_case());
  const RunResult r = run_granflow({"run", c, "--out", out.string()}, dir_);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("adv_0002.h5"), std::string::npos) << r.err;
  EXPECT_EQ(gf::io::read_snapshot((out / "adv_0000.h5").string()).step, 0);
  EXPECT_EQ(gf::io::read_snapshot((out / "adv_0001.h5").string()).step, 5);
  EXPECT_FALSE(fs::exists(out / "adv_0002.h5"));
  EXPECT_FALSE(fs::is_symlink(out / "adv_0002.h5.tmp"));  // the failed temporary is gone
  const std::string series = read_text(out / "adv.xdmf");
  EXPECT_NE(series.find("adv_0001.h5"), std::string::npos);
  EXPECT_EQ(series.find("adv_0002.h5"), std::string::npos);
  // history.csv has a row per written snapshot, none for the failed one.
  std::istringstream h(read_text(out / "history.csv"));
  int lines = 0;
  for (std::string l; std::getline(h, l);) ++lines;
  EXPECT_EQ(lines, 3);
}

// Shipped case files with one bad key each: Phi at or above Phimax in the cooling and shear scenes
// (checked by their builders, as in the dam-break one, so the run exits 2 before writing its folder),
// and S0 = 0 in the segregation column (the message names segregation.S0, not segregation.T).
TEST_F(BadInputTest, SceneParameterMistakesExitWithCode2NamingTheirKeyBeforeAnyOutput) {
  struct SceneCase {
    const char* scene;
    std::vector<std::string> sets;
    const char* key;
  };
  const std::vector<SceneCase> cases = {
      {"haff-yield", {"initial.Phi=0.632"}, "initial.Phi"},
      {"haff-yield", {"initial.Phi=0.65"}, "initial.Phi"},
      {"shear", {"initial.Phi=0.632"}, "initial.Phi"},
      {"segregation-column", {"segregation.S0=0"}, "segregation.S0"},
      {"segregation-column", {"segregation.T=0"}, "segregation.T"},
      {"tumbler", {"segregation.law=shear"}, "segregation.law"},
      {"segregation-column", {"segregation.law=shear_rate"}, "segregation.law"},
      {"lithostatic", {"segregation.law=shear_rate"}, "segregation.law"},
  };
  for (const SceneCase& c : cases) {
    const fs::path out = dir_ / "out";
    std::vector<std::string> args = {"run", std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + c.scene + ".toml", "--out",
                                     out.string()};
    for (const auto& s : c.sets) args.insert(args.end(), {"--set", s});
    const RunResult r = run_granflow(args, dir_);
    EXPECT_EQ(r.exit_code, 2) << c.scene << " " << c.sets[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << c.scene << ": expected '" << c.key << "' in: " << r.err;
    if (std::string(c.key) == "segregation.S0") {
      EXPECT_EQ(r.err.find("segregation.T"), std::string::npos) << "S0 = 0 must not blame T: " << r.err;
    }
    EXPECT_FALSE(fs::exists(out)) << c.scene << ": the output folder was created";
  }
}
