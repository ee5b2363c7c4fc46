#pragma once
// Checkpoints: everything `granflow run --restart` needs to continue a run bitwise as if it had
// never stopped (same backend and thread count): the conserved state, the time loop's own state
// and the resolved case parameters.
//
// A checkpoint is an HDF5 file in the snapshot layout (io/snapshot.hpp), written atomically:
//   /<field>        every StateLayout field of U on the interior, under its name ("Phi", "Phi_u")
//   attributes      time, step, grid as in a snapshot; checkpoint_format; loop_* (LoopState)
//   text attribute  case_toml: the resolved case (Params::to_toml) the scene is rebuilt from
//   /memory_<name>, attributes memory_<name>: the scene's SolverMemory (absent: none)
#include <string>
#include <vector>

#include "io/snapshot.hpp"
#include "physics/scene.hpp"

namespace gf {

// The time loop's state between steps (beyond the scene's time and step).
struct LoopState {
  double next_output = 0;           // simulated time of the next snapshot
  double next_checkpoint = 0;       // simulated time of the next periodic checkpoint
  int snapshot_index = 0;           // index NNNN of the next <case>_NNNN.h5
  long long last_written_step = -1; // step of the last snapshot (never written twice)
  double last_dt = 0;               // the last step taken (history row of the final state)
  Diagnostics initial;              // at the original start, for the end-of-run report
};

struct Checkpoint {
  io::GridInfo grid;
  double time = 0;
  long long step = 0;
  LoopState loop;
  std::string case_toml;
  std::vector<io::FieldData> conserved;  // in StateLayout order
  SolverMemory memory;
};

// "<dir>/<case_name>_checkpoint.h5"
std::string checkpoint_path(const std::string& dir, const std::string& case_name);

// Writes the scene's state atomically (tmp + rename: the previous checkpoint stays until the new
// one is complete). Throws gf::IoError.
void write_checkpoint(const std::string& path, const Scene& scene, const LoopState& loop,
                      const std::string& case_toml);

// Throws gf::IoError if the file is missing, unreadable or not a granflow checkpoint.
Checkpoint read_checkpoint(const std::string& path);

// Overwrites the scene's U (interior, then refresh_ghosts), time, step and solver memory. Throws gf::InputError
// when the scene's grid or fields differ from the checkpoint's (e.g. grid.nx changed by --set).
void restore_checkpoint(Scene& scene, const Checkpoint& checkpoint, const std::string& source);

}  // namespace gf
