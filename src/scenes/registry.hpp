#pragma once
// Which scenes exist: each declares its parameters (the case-file schema) and builds its Scene from
// validated parameters. The physics a scene carries is fixed here, once per run.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/params.hpp"
#include "physics/run_loop.hpp"
#include "physics/scene.hpp"

namespace gf {

struct SceneDef {
  std::string name;
  std::string summary;
  std::function<void(config::Schema&)> declare;                                  // scene-specific keys
  std::function<std::unique_ptr<Scene>(const config::Params&)> build;            // after validation
  std::string postprocess;  // script (repository-relative) run as: /usr/bin/python3 SCRIPT OUT_DIR CASE_NAME
};

const std::vector<SceneDef>& scene_registry();
const SceneDef& find_scene(const std::string& name, const config::Position& where);  // InputError if unknown

// Keys every case has: case.*, grid.*, time.*, output.*, verify.*.
void declare_common(config::Schema& schema, const std::string& scene);
Grid grid_from(const config::Params& p);
RunControl run_control_from(const config::Params& p, const std::string& out_override);

// A case file (plus --set overrides) turned into its scene definition and validated parameters.
struct LoadedCase {
  const SceneDef* scene;
  config::Params params;
};
LoadedCase load_case(const std::string& path, const std::vector<std::string>& overrides);
// The same from case text (a checkpoint's embedded case); source_name appears in error positions.
LoadedCase load_case_text(const std::string& toml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides);

}  // namespace gf
