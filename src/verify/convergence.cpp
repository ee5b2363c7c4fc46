#include "verify/convergence.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "physics/scene.hpp"
#include "scenes/registry.hpp"

namespace gf {

std::string find_case_file(const std::string& name) {
  namespace fs = std::filesystem;
  for (const fs::path& p : {fs::path("cases") / (name + ".toml"), fs::path(GRANFLOW_SOURCE_DIR) / "cases" / (name + ".toml")})
    if (fs::exists(p)) return p.string();
  throw InputError("verify: no case file cases/" + name + ".toml (looked in ./cases and " GRANFLOW_SOURCE_DIR "/cases)");
}

std::vector<ConvergenceRow> run_convergence(const VerifyOptions& opt) {
  const std::string file = find_case_file(opt.name);
  const LoadedCase base = load_case(file, opt.overrides);  // validates once before any work
  const int levels = opt.levels > 0 ? opt.levels : base.params.integer("verify.levels");
  // The case's [verify] grid and end time, unless the command line sets the grid or end time itself.
  const auto set_on_command_line = [&](const std::string& key) {
    for (const std::string& o : opt.overrides)
      if (o.rfind(key + "=", 0) == 0) return true;
    return false;
  };
  const auto coarsest = [&](const char* verify_key, const char* grid_key) {
    const int n = base.params.integer(verify_key);
    return n > 0 && !set_on_command_line(grid_key) ? n : base.params.integer(grid_key);
  };
  const int nx0 = coarsest("verify.nx", "grid.nx"), ny0 = coarsest("verify.ny", "grid.ny");
  const double t_end = set_on_command_line("time.t_end") ? 0.0 : base.params.real("verify.t_end");
  const bool refine_x = base.params.str("verify.refine") == "xy";
  bool self_convergence = false;
  std::vector<ConvergenceRow> rows;
  std::vector<double> previous;  // self-convergence: Phi of the previous (coarser) level
  for (int l = 0; l < levels; ++l) {
    std::vector<std::string> ov = opt.overrides;
    const int nx = refine_x ? nx0 << l : nx0, ny = ny0 > 1 ? ny0 << l : 1;
    ov.push_back("grid.nx=" + std::to_string(nx));
    ov.push_back("grid.ny=" + std::to_string(ny));
    if (t_end > 0) {
      std::ostringstream t;
      t.precision(17);
      t << "time.t_end=" << t_end;
      ov.push_back(t.str());
    }
    ov.push_back("output.enabled=false");
    ov.push_back("output.checkpoint_interval=0.0");
    const LoadedCase lc = load_case(file, ov);
    auto scene = lc.scene->build(lc.params);
    RunControl ctl = run_control_from(lc.params, "");
    ctl.progress = false;
    const auto t0 = std::chrono::steady_clock::now();
    const RunSummary s = run_scene(*scene, ctl);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto err = scene->error_vs_exact();
    if (!err) {
      // No exact solution: self-convergence. Row l holds the difference between level l-1 and level
      // l averaged onto level l-1's cells, relative to the mean of |Phi| (first row: none).
      const Grid& g = scene->state().grid;
      std::vector<double> phi = interior_to_host(g, scene->state().U, 0);
      ErrorNorms e{std::nan(""), std::nan(""), std::nan("")};
      if (!previous.empty()) {
        const int fx = refine_x ? 2 : 1, cx = g.nx / fx, cy = ny > 1 ? g.ny / 2 : 1, fy = ny > 1 ? 2 : 1;
        std::vector<double> restricted(previous.size());
        double mean = 0;
        for (int j = 0; j < cy; ++j)
          for (int i = 0; i < cx; ++i) {
            double sum = 0;
            for (int b = 0; b < fy; ++b)
              for (int a = 0; a < fx; ++a) sum += phi[size_t(fy * j + b) * g.nx + fx * i + a];
            restricted[size_t(j) * cx + i] = sum / (fx * fy);
            mean += std::abs(previous[size_t(j) * cx + i]);
          }
        mean /= double(previous.size());
        e = error_norms(restricted, previous);
        e.l1 /= mean;
        e.l2 /= mean;
        e.linf /= mean;
      }
      err = e;
      previous = std::move(phi);
      self_convergence = true;
    }
    ConvergenceRow r;
    r.nx = nx;
    r.ny = ny;
    r.cells = (long long)nx * ny;
    r.l1 = err->l1;
    r.l2 = err->l2;
    r.linf = err->linf;
    r.wall_s = wall;
    r.steps = s.steps;
    if (rows.size() >= (self_convergence ? 2u : 1u))
      r.order_l1 = std::log(rows.back().l1 / r.l1) /
                   std::log(refine_x ? double(nx) / rows.back().nx : double(ny) / rows.back().ny);
    rows.push_back(r);
  }
  return rows;
}

std::string format_table(const std::string& name, const std::vector<ConvergenceRow>& rows) {
  std::ostringstream os;
  char line[256];
  os << "verify " << name;
  if (!rows.empty() && std::isnan(rows.front().l1))
    os << " (no exact solution: self-convergence, each row the relative difference of Phi to the coarser level)";
  os << "\n";
  std::snprintf(line, sizeof line, "%12s %10s %12s %7s %12s %12s %10s %9s\n", "resolution", "cells", "L1", "order",
                "L2", "Linf", "wall_s", "steps");
  os << line;
  for (const auto& r : rows) {
    const std::string res = std::to_string(r.nx) + "x" + std::to_string(r.ny);
    char order[16];
    if (&r == &rows.front() || !std::isfinite(r.order_l1) || (std::isnan(rows.front().l1) && &r == &rows[1]))
      std::snprintf(order, sizeof order, "%7s", "-");
    else std::snprintf(order, sizeof order, "%7.3f", r.order_l1);
    std::snprintf(line, sizeof line, "%12s %10lld %12.4e %s %12.4e %12.4e %10.3f %9lld\n", res.c_str(), r.cells, r.l1,
                  order, r.l2, r.linf, r.wall_s, r.steps);
    os << line;
  }
  return os.str();
}

void write_convergence_csv(const std::string& path, const std::vector<ConvergenceRow>& rows) {
  std::ostringstream os;
  os << "cells,nx,ny,error_l1,order,error_l2,error_linf,wall_s,steps\n";
  os.precision(10);
  for (const auto& r : rows)
    os << r.cells << "," << r.nx << "," << r.ny << "," << r.l1 << "," << r.order_l1 << "," << r.l2 << "," << r.linf
       << "," << r.wall_s << "," << r.steps << "\n";
  io::write_text_atomic(path, os.str());
}

}  // namespace gf
