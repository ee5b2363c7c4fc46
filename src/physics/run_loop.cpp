#include "physics/run_loop.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/errors.hpp"
#include "core/phase_timer.hpp"
#include "io/history.hpp"
#include "io/snapshot.hpp"
#include "io/xdmf_series.hpp"

namespace gf {

namespace {

io::GridInfo grid_info(const Grid& g) {
  io::GridInfo gi;
  gi.nx = g.nx;
  gi.ny = g.ny;
  gi.nz = g.nz;
  gi.x0 = g.x0;
  gi.y0 = g.y0;
  gi.z0 = g.z0;
  gi.dx = g.dx;
  gi.dy = g.dy;
  gi.dz = g.nz > 1 ? g.dz : g.dx;
  return gi;
}

std::vector<std::string> history_columns(const Scene& scene) {
  std::vector<std::string> c = {"time", "step", "dt", "total_mass", "total_small_mass", "kinetic_energy", "max_T",
                                "wall_s"};
  for (const auto& e : scene.extra_columns()) c.push_back(e);
  return c;
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(2) != 0) {}
  void show(double t, double t_end, long long step, double dt, double wall, bool force) {
    if (!enabled_) return;
    const double since = wall - last_;
    if (!force && since < (tty_ ? 0.5 : 10.0)) return;
    last_ = wall;
    const double frac = t_end > 0 ? t / t_end : 1;
    const double left = frac > 0 ? wall * (1 - frac) / frac : 0;
    std::fprintf(stderr, "%st = %.4g / %.4g s  step %lld  dt %.3e s  wall %.1f s  left ~%.0f s%s", tty_ ? "\r" : "",
                 t, t_end, step, dt, wall, left, tty_ ? "   " : "\n");
    if (force && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  double last_ = -1e30;
};

}  // namespace

RunSummary run_scene(Scene& scene, const RunControl& ctl) {
  RunSummary sum;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  State& st = scene.state();
  const Grid& grid = st.grid;

  std::unique_ptr<io::XdmfSeries> xdmf;
  std::unique_ptr<io::History> history;
  int snap_index = 0;
  long long last_written_step = -1;
  auto write_output = [&](double dt) {
    if (!ctl.write_output || last_written_step == st.step) return;
    last_written_step = st.step;
    ScopedPhase phase("output");
    const Diagnostics d = scene.diagnostics();
    std::vector<double> row = {st.time, double(st.step), dt, d.total_mass, d.total_small, d.kinetic_energy, d.max_T,
                               wall()};
    for (double v : scene.extra_values()) row.push_back(v);
    history->row(row);
    io::Snapshot snap;
    snap.grid = grid_info(grid);
    snap.time = st.time;
    snap.step = st.step;
    snap.fields = scene.output_fields();
    char name[64];
    std::snprintf(name, sizeof name, "_%04d.h5", snap_index++);
    const std::string file = ctl.case_name + name;
    io::write_snapshot(ctl.out_dir + "/" + file, snap);
    xdmf->add(file, snap);
    ++sum.snapshots;
  };

  if (ctl.write_output) {
    xdmf = std::make_unique<io::XdmfSeries>(ctl.out_dir, ctl.case_name);
    history = std::make_unique<io::History>(ctl.out_dir + "/history.csv", history_columns(scene));
  }
  sum.initial = scene.diagnostics();
  write_output(0);

  Progress progress(ctl.progress);
  double next_out = ctl.output_interval > 0 ? st.time + ctl.output_interval : ctl.t_end;
  double dt = 0;
  const double eps_t = 1e-12 * (ctl.t_end > 0 ? ctl.t_end : 1);
  while (st.time < ctl.t_end - eps_t && (ctl.max_steps < 0 || sum.steps < ctl.max_steps)) {
    dt = std::min(scene.stable_dt(), ctl.dt_max);
    if (!(dt > 0) || !std::isfinite(dt))
      throw NumericalError("time step collapsed to " + std::to_string(dt) + " s at t = " + std::to_string(st.time) +
                           " s, step " + std::to_string(st.step));
    // Land exactly on output times and the end time; avoid a sliver step just before them.
    const double target = std::min(next_out, ctl.t_end);
    if (st.time + dt > target - 1e-3 * dt) dt = target - st.time;
    scene.advance(dt);
    ++sum.steps;
    if (st.time >= next_out - eps_t) {
      write_output(dt);
      next_out = std::min(next_out + (ctl.output_interval > 0 ? ctl.output_interval : ctl.t_end), ctl.t_end);
      if (next_out <= st.time + eps_t) next_out = ctl.t_end;
    }
    progress.show(st.time, ctl.t_end, st.step, dt, wall(), false);
  }
  write_output(dt);  // the final state is always kept (a no-op if this step was just written)
  progress.show(st.time, ctl.t_end, st.step, dt, wall(), true);
  sum.final = scene.diagnostics();
  sum.wall_seconds = wall();
  sum.cell_updates_per_second = sum.wall_seconds > 0 ? double(sum.steps) * double(grid.cells()) / sum.wall_seconds : 0;
  return sum;
}

}  // namespace gf
