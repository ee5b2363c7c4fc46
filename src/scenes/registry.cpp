#include "scenes/registry.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "scenes/scene_builders.hpp"

namespace gf {

const std::vector<SceneDef>& scene_registry() {
  static const std::vector<SceneDef> defs = [] {
    std::vector<SceneDef> d = {advection_scene_def(), segregation_column_scene_def(),
                               segregation_diffusive_scene_def(), segregation_tilted_scene_def()};
    for (auto& f : flow_scene_defs()) d.push_back(std::move(f));
    d.push_back(tumbler_scene_def());
    for (auto& f : extreme_scene_defs()) d.push_back(std::move(f));
    return d;
  }();
  return defs;
}

const SceneDef& find_scene(const std::string& name, const config::Position& where) {
  std::string known;
  for (const auto& d : scene_registry()) {
    if (d.name == name) return d;
    known += (known.empty() ? "" : ", ") + d.name;
  }
  throw InputError(where.str() + ": case.scene: unknown scene '" + name + "' (known: " + known + ")");
}

void declare_common(config::Schema& s, const std::string& scene) {
  s.string("case.name", scene, "case name: output files are <name>_NNNN.h5, <name>.xdmf");
  s.choice("case.scene", scene, {scene}, "which scene this case runs");
  s.integer("grid.nx", 64, "interior cells in x").min(4);
  s.integer("grid.ny", 64, "interior cells in y").min(1);
  s.real("grid.lx", 1.0, "domain length in x [m]").positive();
  s.real("grid.ly", 1.0, "domain length in y [m]").positive();
  s.real("grid.x0", 0.0, "lower x corner [m]");
  s.real("grid.y0", 0.0, "lower y corner [m]");
  s.real("time.t_end", 1.0, "end time [s]").positive();
  s.real("time.cfl", 0.4, "CFL number of the explicit hyperbolic step").positive().max(1.0);
  s.real("time.dt_max", 1e30, "upper bound on the time step [s]; the stable step always limits it").positive();
  s.integer("time.max_steps", -1, "stop after this many steps (-1: no limit)").min(-1);
  s.integer("time.step_retries", 4,
            "a step that goes bad (a bound, a non-finite value, a solver) is taken again from the last good "
            "state with half the step, at most this many times (0: the run stops at once)")
      .min(0).max(30);
  s.real("output.interval", 0.0, "simulated time between snapshots [s] (0: initial and final only)").min(0.0);
  s.real("output.checkpoint_interval", 0.0,
         "simulated time between checkpoints <name>_checkpoint.h5 [s] (0: only at the end); "
         "granflow run --restart continues from one").min(0.0);
  s.boolean("output.enabled", true, "write snapshots, XDMF, history and checkpoints (false: nothing at all)");
  s.integer("verify.levels", 3, "default number of resolutions for granflow verify").min(2).max(8);
  s.choice("verify.refine", "xy", {"xy", "y"},
           "directions granflow verify refines (y: nx stays, for a problem uniform in x)");
  s.integer("verify.nx", 0, "granflow verify's coarsest grid in x (0, or --set grid.nx: grid.nx)").min(0);
  s.integer("verify.ny", 0, "granflow verify's coarsest grid in y (0, or --set grid.ny: grid.ny)").min(0);
  s.real("verify.t_end", 0.0, "granflow verify's end time [s] (0, or --set time.t_end: time.t_end), e.g. once a settling bed has rested")
      .min(0.0);
}

Grid grid_from(const config::Params& p) {
  Grid g;
  g.nx = p.integer("grid.nx");
  g.ny = p.integer("grid.ny");
  g.nz = 1;
  g.x0 = p.real("grid.x0");
  g.y0 = p.real("grid.y0");
  g.dx = p.real("grid.lx") / g.nx;
  g.dy = p.real("grid.ly") / g.ny;
  g.dz = g.dx;
  return g;
}

RunControl run_control_from(const config::Params& p, const std::string& out_override) {
  RunControl c;
  c.case_name = p.str("case.name");
  c.out_dir = out_override.empty() ? "out/" + c.case_name : out_override;
  c.t_end = p.real("time.t_end");
  c.dt_max = p.real("time.dt_max");
  c.max_steps = p.integer("time.max_steps");
  c.step_retries = p.integer("time.step_retries");
  c.output_interval = p.real("output.interval");
  c.write_output = p.boolean("output.enabled");
  // Output off writes nothing, so a case's periodic checkpoints go with it (tests and benchmarks
  // switch output off on the shipped cases).
  c.checkpoint_interval = c.write_output ? p.real("output.checkpoint_interval") : 0.0;
  c.case_toml = p.to_toml();
  return c;
}

namespace {
LoadedCase load_raw(const config::RawCase& raw, const std::string& path) {
  const std::string scene_name = raw.get_string("case.scene", "");
  if (scene_name.empty()) throw InputError(path + ": case.scene: missing (the scene this case runs)");
  const SceneDef& def = find_scene(scene_name, config::Position{path, 0, 0});
  config::Schema schema;
  declare_common(schema, scene_name);
  def.declare(schema);
  return {&def, config::Params::validate(schema, raw)};
}
}  // namespace

LoadedCase load_case(const std::string& path, const std::vector<std::string>& overrides) {
  return load_raw(config::RawCase::from_file(path, overrides), path);
}

LoadedCase load_case_text(const std::string& toml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  return load_raw(config::RawCase::from_string(toml_text, source_name, overrides), source_name);
}

}  // namespace gf
