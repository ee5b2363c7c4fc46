// granflow command line: run, verify, info. Errors are exceptions caught here and mapped to exit
// codes: 2 bad input (before any work starts), 3 numerical failure, 1 anything else.
#include <Kokkos_Core.hpp>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/device_check.hpp"
#include "core/errors.hpp"
#include "core/phase_timer.hpp"
#include "core/runtime_info.hpp"
#include "core/stop_request.hpp"
#include "io/atomic_file.hpp"
#include "physics/checkpoint.hpp"
#include "scenes/registry.hpp"
#include "verify/convergence.hpp"

namespace {

// A case file (plus --set) or a checkpoint's embedded case (plus --set), validated, with the scene built
// and, on restart, its state restored: everything that can be wrong with the input is found here,
// before a folder is made or a step is taken.
struct PreparedRun {
  std::unique_ptr<gf::Scene> scene;
  std::string scene_name;
  std::string postprocess;
  gf::RunControl control;
  std::string case_toml;
};

PreparedRun prepare_run(const std::string& case_file, const std::vector<std::string>& sets, const std::string& out,
                        const std::string& restart) {
  if (case_file.empty() == restart.empty())
    throw gf::InputError(case_file.empty() ? "granflow run: give a case file or --restart CHECKPOINT"
                                           : "granflow run: give either a case file or --restart CHECKPOINT, not both");
  PreparedRun r;
  if (restart.empty()) {
    gf::LoadedCase lc = gf::load_case(case_file, sets);
    r.scene = lc.scene->build(lc.params);
    r.scene_name = lc.scene->name;
    r.postprocess = lc.scene->postprocess;
    r.control = gf::run_control_from(lc.params, out);
    r.case_toml = lc.params.to_toml();
    return r;
  }
  gf::Checkpoint ck;
  try {
    ck = gf::read_checkpoint(restart);
  } catch (const gf::IoError& e) {
    throw gf::InputError("--restart " + restart + ": " + e.what());
  }
  gf::LoadedCase lc = gf::load_case_text(ck.case_toml, restart + " (embedded case)", sets);
  r.scene = lc.scene->build(lc.params);
  r.scene_name = lc.scene->name;
  r.postprocess = lc.scene->postprocess;
  gf::restore_checkpoint(*r.scene, ck, "--restart " + restart);
  // By default a restart continues in the folder the checkpoint is in.
  const std::string dir = std::filesystem::path(restart).parent_path().string();
  r.control = gf::run_control_from(lc.params, out.empty() ? (dir.empty() ? std::string(".") : dir) : out);
  r.control.resume = ck.loop;
  r.case_toml = lc.params.to_toml();
  return r;
}

int run_command(const std::string& case_file, const std::vector<std::string>& sets, const std::string& out,
                const std::string& restart, bool count_kernels) {
  PreparedRun r = prepare_run(case_file, sets, out, restart);
  if (count_kernels) gf::count_kernel_launches();
  const gf::RunControl& ctl = r.control;
  gf::Scene& scene = *r.scene;
  if (ctl.write_output) {
    std::error_code ec;
    std::filesystem::create_directories(ctl.out_dir, ec);
    if (ec) throw gf::IoError("cannot create output folder '" + ctl.out_dir + "': " + ec.message());
    if (!std::filesystem::is_directory(ctl.out_dir))
      throw gf::IoError("cannot use output folder '" + ctl.out_dir + "': it exists and is not a folder");
    gf::io::write_text_atomic(ctl.out_dir + "/run.toml", r.case_toml);
  }
  std::cerr << "granflow: " << r.scene_name << " on " << scene.state().grid.nx << "x" << scene.state().grid.ny
            << " cells, " << gf::ExecSpace::name() << " x" << gf::ExecSpace().concurrency() << ", output "
            << (ctl.write_output ? ctl.out_dir : std::string("off"));
  if (ctl.resume) std::cerr << ", restarted at t = " << scene.state().time << " s, step " << scene.state().step;
  std::cerr << "\n";
  const gf::RunSummary s = gf::run_scene(scene, ctl);
  std::printf("finished: t = %.6g s, %lld steps, %.2f s wall, %.3e cell-updates/s, %d snapshots\n",
              scene.state().time, s.steps, s.wall_seconds, s.cell_updates_per_second, s.snapshots);
  if (s.rejected_steps > 0)
    std::printf("rejected steps: %lld (taken again with half the step; the first ten are listed above)\n",
                s.rejected_steps);
  std::printf("mass: %.15e -> %.15e (rel. change %.2e)\n", s.initial.total_mass, s.final.total_mass,
              s.initial.total_mass != 0 ? (s.final.total_mass - s.initial.total_mass) / s.initial.total_mass : 0.0);
  std::printf("wall time by phase:\n");
  gf::PhaseTimers::global().report(std::cout, s.wall_seconds, s.steps);
  if (!r.postprocess.empty() && ctl.write_output) {
    // Figures and profiles (the scene's own script; needs /usr/bin/python3 with h5py and matplotlib).
    const std::string script = std::string(GRANFLOW_SOURCE_DIR) + "/" + r.postprocess;
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + ctl.out_dir + "' '" + ctl.case_name + "'";
    std::fflush(stdout);
    if (std::system(cmd.c_str()) != 0) std::cerr << "granflow: note: post-processing failed: " << cmd << "\n";
  }
  return gf::kExitOk;
}

int verify_command(const gf::VerifyOptions& opt_in) {
  gf::VerifyOptions opt = opt_in;
  if (opt.out_dir.empty()) opt.out_dir = "out/verify-" + opt.name;
  const auto rows = gf::run_convergence(opt);
  std::cout << gf::format_table(opt.name, rows);
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw gf::IoError("cannot create output folder '" + opt.out_dir + "': " + ec.message());
  const std::string csv = opt.out_dir + "/convergence.csv";
  gf::write_convergence_csv(csv, rows);
  std::cout << "wrote " << csv << "\n";
  const std::string script = std::string(GRANFLOW_SOURCE_DIR) + "/scripts/plot_convergence.py";
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + csv + "' '" + opt.out_dir +
                          "/convergence.png' '" + opt.name + "' >/dev/null 2>&1";
  if (std::filesystem::exists("/usr/bin/python3") && std::system(cmd.c_str()) == 0)
    std::cout << "wrote " << opt.out_dir << "/convergence.png\n";
  else
    std::cerr << "granflow: note: no plot (needs /usr/bin/python3 with matplotlib)\n";
  return gf::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granflow: finite-volume solver for dry granular flows of two particle sizes with segregation"};
  app.require_subcommand(1);
  std::string case_file, out, restart;
  std::vector<std::string> sets;
  auto* run = app.add_subcommand("run", "run a case file, or continue a run from its checkpoint");
  run->add_option("case", case_file, "case file (TOML)");
  run->add_option("--restart", restart,
                  "continue from a checkpoint (<case>_checkpoint.h5) with its embedded case and --set overrides");
  run->add_option("--set", sets, "override a case parameter: section.key=value (repeatable)");
  run->add_option("--out", out, "output folder (default out/<case name>; on restart the checkpoint's folder)");
  bool count_kernels = false;
  run->add_flag("--count-kernels", count_kernels,
                "count kernel launches per phase and step (Kokkos tool hooks; may fence after each launch on a GPU)");
  gf::VerifyOptions vopt;
  auto* verify = app.add_subcommand("verify", "convergence study of a verification case against its exact solution");
  verify->add_option("name", vopt.name, "case name (cases/<name>.toml)")->required();
  verify->add_option("--levels", vopt.levels, "number of resolutions (default: the case's verify.levels)")
      ->check(CLI::Range(2, 8));
  verify->add_option("--out", vopt.out_dir, "output folder (default out/verify-<name>)");
  verify->add_option("--set", vopt.overrides, "override a case parameter: section.key=value (repeatable)");
  auto* info = app.add_subcommand("info", "version, Kokkos version, backends, execution space, threads");

  // Unset OMP_PROC_BIND means no binding anyway; saying so keeps Kokkos' advice off stderr.
  setenv("OMP_PROC_BIND", "false", 0);
  // Kokkos takes its own --kokkos-* flags, CLI11 the rest; --help is granflow's (Kokkos would print
  // its own two pages of options for it: `--kokkos-help` shows those).
  std::vector<char*> kokkos_argv, cli_argv;
  for (int n = 0; n < argc; ++n) {
    const std::string a = argv[n];
    if (a != "--help" && a != "-h") kokkos_argv.push_back(argv[n]);
    if (n == 0 || a.rfind("--kokkos-", 0) != 0) cli_argv.push_back(argv[n]);
  }
  int kokkos_argc = int(kokkos_argv.size());
  kokkos_argv.push_back(nullptr);
  // The command line is read before Kokkos starts: --help and usage errors need no device.
  try {
    app.parse(int(cli_argv.size()), cli_argv.data());
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? gf::kExitOk : gf::kExitBadInput;
  }
  std::optional<Kokkos::ScopeGuard> kokkos;
  try {
    // Kokkos aborts the process when a GPU build finds no device: ask first, and say so.
    const std::string no_device = gf::device_unavailable_reason();
    if (!no_device.empty()) {
      if (*info) gf::print_build_info(std::cout);
      std::cerr << "granflow: error: " << no_device << "\n";
      return gf::kExitOther;
    }
    (void)kokkos.emplace(kokkos_argc, kokkos_argv.data());  // ScopeGuard is [[nodiscard]] in Kokkos 4
    if (*info) {
      gf::print_runtime_info(std::cout);
      return gf::kExitOk;
    }
    gf::install_stop_handlers();  // SIGTERM / SIGINT: stop after the current step, state written
    if (*run) return run_command(case_file, sets, out, restart, count_kernels);
    if (*verify) return verify_command(vopt);
  } catch (const gf::InputError& e) {
    std::cerr << "granflow: error: " << e.what() << "\n";
    return gf::kExitBadInput;
  } catch (const gf::Interrupted& e) {
    std::cerr << "granflow: " << e.what() << "\n";
    return 128 + e.signal;
  } catch (const gf::NumericalError& e) {
    std::cerr << "granflow: numerical failure: " << e.what() << "\n";
    return gf::kExitNumerical;
  } catch (const std::exception& e) {
    std::cerr << "granflow: error: " << e.what() << "\n";
    return gf::kExitOther;
  }
  return gf::kExitOther;
}
