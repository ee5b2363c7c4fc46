#pragma once
// Runs the real granflow binary (GRANFLOW_BINARY) from tests: exit code, stdout and stderr, or a
// background process to kill. Plus a fresh temporary folder per test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace gf::test {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;  // -1: killed by a signal
  std::string out, err;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts `granflow args...` with stdout/stderr into the given files; returns the child's pid.
inline pid_t spawn_granflow(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  std::vector<std::string> argv_s = {GRANFLOW_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(127);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

inline int wait_exit_code(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -2;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs granflow to completion; `scratch` holds its captured output.
inline RunResult run_granflow(const std::vector<std::string>& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  RunResult r;
  r.exit_code = wait_exit_code(spawn_granflow(args, out, err));
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// A fresh folder per test under the system temp folder, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("granflow_") + info->test_suite_name() + "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Writes a case file into the test folder and returns its path.
  std::string write_case(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

// A small, quick advection case: 32 x 16 cells, dt = 0.01 s exactly (CFL 0.4, |u|/dx + |v|/dy = 40).
inline std::string small_advection_case(const std::string& extra = "") {
  return "[case]\nname = \"adv\"\nscene = \"advection\"\n"
         "[grid]\nnx = 32\nny = 16\n"
         "[time]\nt_end = 0.4\ncfl = 0.4\n"
         "[output]\ninterval = 0.05\n"
         "[advection]\nvelocity = [1.0, 0.5]\n" + extra;
}

}  // namespace gf::test
