#pragma once
// The time loop shared by every scene: step with the scheme's stable dt (a requested dt_max only
// lowers it), write snapshots + XDMF + history at output times and checkpoints at checkpoint times,
// show progress, and check the state after every step. A state that goes bad (non-finite, a scene
// bound violated, a NumericalError from the scene's own solvers) is retried from the last good state
// with half the step (RunControl::step_retries times); after that it stops the run with a
// gf::NumericalError naming time, step, cell and fields, after the last good state has been
// written as <case>_failed_last_good.h5.
#include <optional>
#include <string>

#include "physics/checkpoint.hpp"
#include "physics/scene.hpp"

namespace gf {

struct RunControl {
  std::string case_name = "case";
  std::string out_dir = "out/case";
  Real t_end = 1;
  Real dt_max = 1e30;           // upper bound on the step; the scheme's stable step always wins
  Real output_interval = 0;     // simulated time between snapshots; 0: only the initial and final state
  Real checkpoint_interval = 0; // simulated time between checkpoints; 0: only at the end of the run
  long long max_steps = -1;     // stop at this step number, counted from the original start (< 0: no limit)
  int step_retries = 0;         // a bad step is retried from the last good state with dt halved, this often
  bool write_output = true;
  bool progress = true;
  std::string case_toml;             // the resolved case, embedded in every checkpoint
  std::optional<LoopState> resume;   // continue from a checkpoint (its state already restored)
};

struct RunSummary {
  long long steps = 0;  // taken by this call
  long long rejected_steps = 0;  // bad steps taken again with half the step
  double wall_seconds = 0;
  double cell_updates_per_second = 0;
  int snapshots = 0;    // written by this call
  Diagnostics initial, final;
};

// "<out_dir>/<case>_failed_last_good.h5": the snapshot a failed run leaves of its last good state.
std::string failed_last_good_path(const RunControl& control);

RunSummary run_scene(Scene& scene, const RunControl& control);

}  // namespace gf
