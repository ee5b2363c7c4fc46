#pragma once
// What the flow-scene tests share: a scene from a shipped case file with overrides, its FlowScene,
// and a run to a time or a number of steps without output.
#include <memory>
#include <string>
#include <vector>

#include "physics/flow/flow_scene.hpp"
#include "physics/run_loop.hpp"
#include "scenes/registry.hpp"

namespace gf::test {

inline std::unique_ptr<Scene> build(const std::string& name, std::vector<std::string> sets) {
  sets.push_back("output.enabled=false");
  const LoadedCase lc = load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + name + ".toml", sets);
  return lc.scene->build(lc.params);
}

inline FlowScene<false>& flow(Scene& s) { return dynamic_cast<FlowScene<false>&>(s); }

inline void run_to(Scene& s, double t_end, long long max_steps = -1) {
  RunControl c;
  c.t_end = t_end;
  c.max_steps = max_steps;
  c.write_output = false;
  c.progress = false;
  run_scene(s, c);
}

}  // namespace gf::test
