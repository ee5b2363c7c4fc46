#pragma once
// The time loop shared by every scene: step with the scheme's stable dt (a requested dt_max only
// lowers it), write snapshots + XDMF + history at output times, show progress, check the state.
#include <string>

#include "physics/scene.hpp"

namespace gf {

struct RunControl {
  std::string case_name = "case";
  std::string out_dir = "out/case";
  Real t_end = 1;
  Real dt_max = 1e30;           // upper bound on the step; the scheme's stable step always wins
  Real output_interval = 0;     // simulated time between snapshots; 0: only the initial and final state
  long long max_steps = -1;     // stop after this many steps (< 0: no limit)
  bool write_output = true;
  bool progress = true;
};

struct RunSummary {
  long long steps = 0;
  double wall_seconds = 0;
  double cell_updates_per_second = 0;
  int snapshots = 0;
  Diagnostics initial, final;
};

RunSummary run_scene(Scene& scene, const RunControl& control);

}  // namespace gf
