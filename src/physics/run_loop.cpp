#include "physics/run_loop.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/errors.hpp"
#include "core/phase_timer.hpp"
#include "core/stop_request.hpp"
#include "io/history.hpp"
#include "io/snapshot.hpp"
#include "io/text_format.hpp"
#include "io/xdmf_series.hpp"
#include "physics/state_check.hpp"

namespace gf {

namespace {

std::vector<std::string> history_columns(const Scene& scene) {
  std::vector<std::string> c = {"time", "step", "dt", "total_mass", "total_small_mass", "kinetic_energy", "max_T",
                                "wall_s"};
  for (const auto& e : scene.extra_columns()) c.push_back(e);
  // What set the step (StepReason's number, physics/step_limit.hpp) and its interior cell (-1: none).
  for (const char* e : {"dt_limit", "dt_limit_i", "dt_limit_j"}) c.push_back(e);
  return c;
}

std::string snapshot_name(const std::string& case_name, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "_%04d.h5", index);
  return case_name + name;
}

std::string when(const State& st) {
  return "t = " + io::format_double(st.time) + " s, step " + std::to_string(st.step);
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(2) != 0) {}
  void show(double t, double t_end, long long step, double dt, const StepLimit& why, double wall, bool force) {
    if (!enabled_) return;
    const double since = wall - last_;
    if (!force && since < (tty_ ? 0.5 : 10.0)) return;
    last_ = wall;
    const double frac = t_end > 0 ? t / t_end : 1;
    const double left = frac > 0 ? wall * (1 - frac) / frac : 0;
    char cell[48] = "";
    if (why.i >= 0) std::snprintf(cell, sizeof cell, " at i = %d, j = %d", why.i, why.j);
    std::fprintf(stderr, "%st = %.4g / %.4g s  step %lld  dt %.3e s (%s%s)  wall %.1f s  left ~%.0f s%s",
                 tty_ ? "\r" : "", t, t_end, step, dt, step_reason_name(why.reason), cell, wall, left,
                 tty_ ? "   " : "\n");
    if (force && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  double last_ = -1e30;
};

// Lists the snapshots a restarted run wrote before its checkpoint again (those still in the folder).
void relist_earlier_snapshots(io::XdmfSeries& xdmf, const RunControl& ctl, int count) {
  for (int n = 0; n < count; ++n) {
    const std::string file = snapshot_name(ctl.case_name, n);
    const std::string path = ctl.out_dir + "/" + file;
    if (!std::filesystem::exists(path)) continue;  // a restart into another folder
    xdmf.add_without_writing(file, io::read_snapshot_metadata(path));
  }
  if (count > 0) xdmf.write();
}

}  // namespace

std::string failed_last_good_path(const RunControl& ctl) {
  return ctl.out_dir + "/" + ctl.case_name + "_failed_last_good.h5";
}

RunSummary run_scene(Scene& scene, const RunControl& ctl) {
  RunSummary sum;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  State& st = scene.state();
  const Grid& grid = st.grid;
  const double eps_t = 1e-12 * (ctl.t_end > 0 ? ctl.t_end : 1);

  LoopState loop;
  if (ctl.resume) {
    loop = *ctl.resume;
    // A finished run continued with a later time.t_end: its next output time was the old end.
    if (loop.next_output <= st.time + eps_t)
      loop.next_output = ctl.output_interval > 0 ? std::min(st.time + ctl.output_interval, ctl.t_end) : ctl.t_end;
    if (loop.next_checkpoint <= st.time + eps_t)
      loop.next_checkpoint = ctl.checkpoint_interval > 0 ? st.time + ctl.checkpoint_interval : ctl.t_end;
  } else {
    loop.next_output = ctl.output_interval > 0 ? st.time + ctl.output_interval : ctl.t_end;
    loop.next_checkpoint = ctl.checkpoint_interval > 0 ? st.time + ctl.checkpoint_interval : ctl.t_end;
    loop.initial = scene.diagnostics();
  }
  sum.initial = loop.initial;

  std::unique_ptr<io::XdmfSeries> xdmf;
  std::unique_ptr<io::History> history;
  StepLimit limit;  // what set the last step
  auto write_output = [&](double dt) {
    if (!ctl.write_output || loop.last_written_step == st.step) return;
    ScopedPhase phase("output");
    const Diagnostics d = scene.diagnostics();
    std::vector<double> row = {st.time, double(st.step), dt, d.total_mass, d.total_small, d.kinetic_energy, d.max_T,
                               wall()};
    for (double v : scene.extra_values()) row.push_back(v);
    for (int v : {int(limit.reason), limit.i, limit.j}) row.push_back(double(v));
    const io::Snapshot snap = snapshot_of(scene);
    const std::string file = snapshot_name(ctl.case_name, loop.snapshot_index);
    io::write_snapshot(ctl.out_dir + "/" + file, snap);
    xdmf->add(file, snap);
    history->row(row);
    ++loop.snapshot_index;
    loop.last_written_step = st.step;
    ++sum.snapshots;
  };
  auto write_checkpoint_now = [&] {
    if (!ctl.write_output) return;
    ScopedPhase phase("checkpoint");
    write_checkpoint(checkpoint_path(ctl.out_dir, ctl.case_name), scene, loop, ctl.case_toml);
  };

  // The last good state, kept on the device so that a step that goes bad can be retried or still
  // leave it behind: two buffers, filled by the non-finite check itself (one pass over U), the one at
  // `good` is the state of good_time/good_step. Kept when output is on (to write it) or steps may be
  // retried (to roll back).
  Array4 saved[2];
  int good = 0;
  double good_time = st.time;
  long long good_step = st.step;
  const bool keep_good = ctl.write_output || ctl.step_retries > 0;
  if (keep_good)
    for (Array4& a : saved) a = Array4("U_last_good", st.layout.nvar(), grid.nk(), grid.nj(), grid.ni());
  bool have_good = false;  // the initial (or restored) state passed its check
  bool in_step = false;
  auto roll_back = [&] {  // to the last good state
    Kokkos::deep_copy(st.U, saved[good]);
    st.time = good_time;
    st.step = good_step;
    try {
      scene.refresh_ghosts();
    } catch (const std::exception&) {
      // A scene without refresh_ghosts still writes its interior, which is what was restored.
    }
  };
  // Rolls the scene back to the last good state (when a step was in progress), writes it, and
  // returns the error to throw.
  auto failure = [&](const std::string& what) {
    std::string text = "state went bad at " + when(st) + ": " + what;
    if (!have_good) return NumericalError(text + " (the initial state: there is no good state to write)");
    if (!ctl.write_output) return NumericalError(text + " (output off: last good state not written)");
    if (in_step) roll_back();
    try {
      const std::string path = failed_last_good_path(ctl);
      io::write_snapshot(path, snapshot_of(scene));
      text += "; last good state (" + when(st) + ") written to " + path;
    } catch (const std::exception& e) {
      text += std::string("; the last good state could not be written: ") + e.what();
    }
    return NumericalError(text);
  };
  // Checks the state after a step (or the initial one): what is wrong with it, or nothing, and then
  // it is the last good state.
  auto problem = [&]() -> std::optional<std::string> {
    ScopedPhase phase("state_check");
    const int next = have_good ? 1 - good : good;
    if (auto bad = keep_good ? find_non_finite_and_save(st, saved[next]) : find_non_finite(st)) return bad;
    if (auto out_of_bounds = scene.check_state()) return out_of_bounds;
    good = next;
    good_time = st.time;
    good_step = st.step;
    return std::nullopt;
  };
  auto check = [&] {
    if (auto what = problem()) throw failure(*what);
  };

  if (ctl.write_output) {
    xdmf = std::make_unique<io::XdmfSeries>(ctl.out_dir, ctl.case_name);
    std::optional<double> resume_time;
    if (ctl.resume) resume_time = st.time;
    history = std::make_unique<io::History>(ctl.out_dir + "/history.csv", history_columns(scene), resume_time);
    if (ctl.resume) relist_earlier_snapshots(*xdmf, ctl, loop.snapshot_index);
  }
  check();
  have_good = true;
  if (!ctl.resume) write_output(0);  // a restart continues the series: its state was written or will be

  Progress progress(ctl.progress);
  double dt = loop.last_dt;
  while (st.time < ctl.t_end - eps_t && (ctl.max_steps < 0 || st.step < ctl.max_steps)) {
    const double stable = scene.stable_dt();
    limit = scene.step_limit();
    if (ctl.dt_max < stable) limit = {StepReason::DtMax};
    dt = std::min(stable, ctl.dt_max);
    if (!(dt > 0) || !std::isfinite(dt)) throw failure("time step collapsed to " + io::format_double(dt) + " s");
    // Land exactly on output times and the end time; avoid a sliver step just before them.
    const double target = std::min(loop.next_output, ctl.t_end);
    if (st.time + dt > target - 1e-3 * dt) dt = target - st.time;  // the limit still says what set the step
    in_step = true;
    // A step that goes bad (non-finite, a bound, a solver that did not converge) is taken again from
    // the last good state with half the step, up to step_retries times; then the run fails.
    for (int retry = 0;; ++retry) {
      std::optional<std::string> what;
      try {
        scene.advance(dt);
        what = problem();
      } catch (const NumericalError& e) {  // e.g. an implicit solver that did not converge
        what = e.what();
      }
      if (!what) break;
      if (retry >= ctl.step_retries) {
        if (retry > 0) *what += " (after " + std::to_string(retry) + " retries with the step halved, dt = " +
                                io::format_double(dt) + " s)";
        throw failure(*what);
      }
      if (sum.rejected_steps < 10)
        std::fprintf(stderr, "granflow: step %lld at t = %s s rejected (%s); retrying with dt = %s s\n",
                     static_cast<long long>(good_step + 1), io::format_double(good_time).c_str(), what->c_str(),
                     io::format_double(0.5 * dt).c_str());
      ++sum.rejected_steps;
      roll_back();
      dt *= 0.5;
    }
    in_step = false;
    ++sum.steps;
    loop.last_dt = dt;
    if (st.time >= loop.next_output - eps_t) {
      write_output(dt);
      const double interval = ctl.output_interval > 0 ? ctl.output_interval : ctl.t_end;
      loop.next_output = std::min(loop.next_output + interval, ctl.t_end);
      if (loop.next_output <= st.time + eps_t) loop.next_output = ctl.t_end;
    }
    if (ctl.checkpoint_interval > 0 && st.time >= loop.next_checkpoint - eps_t) {
      while (loop.next_checkpoint <= st.time + eps_t) loop.next_checkpoint += ctl.checkpoint_interval;
      write_checkpoint_now();
    }
    progress.show(st.time, ctl.t_end, st.step, dt, limit, wall(), false);
    if (const int sig = stop_signal()) {  // asked to stop: keep this step's state, say how to go on
      std::string text = std::string("stopped by ") + signal_name(sig) + " at " + when(st);
      if (ctl.write_output) {
        write_output(dt);
        write_checkpoint_now();
        const std::string ck = checkpoint_path(ctl.out_dir, ctl.case_name);
        text += "; its state written to the series and to " + ck + "; continue with: granflow run --restart " + ck;
      } else {
        text += " (output off: nothing written)";
      }
      throw Interrupted(text, sig);
    }
  }
  write_output(dt);  // the final state is always kept (a no-op if this step was just written)
  write_checkpoint_now();  // so a finished or step-limited run can be continued
  progress.show(st.time, ctl.t_end, st.step, dt, limit, wall(), true);
  sum.final = scene.diagnostics();
  sum.wall_seconds = wall();
  sum.cell_updates_per_second = sum.wall_seconds > 0 ? double(sum.steps) * double(grid.cells()) / sum.wall_seconds : 0;
  return sum;
}

}  // namespace gf
