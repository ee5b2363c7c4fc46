#pragma once
// A scene owns its state and knows how to advance it. The time loop (physics/run_loop) drives any
// scene the same way; which physics a scene carries is fixed when it is built (compile-time feature
// sets inside), so the loop dispatches once per step, never per cell.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/snapshot.hpp"
#include "mesh/fields.hpp"
#include "physics/step_limit.hpp"

namespace gf {

struct Diagnostics {
  Real total_mass = 0;        // integral of Phi dV
  Real total_small = 0;       // integral of phi dV
  Real kinetic_energy = 0;    // integral of Phi |u|^2 / 2 dV
  Real max_T = 0;
};

// Error of the current state against the scene's exact solution, per unit volume.
struct ErrorNorms {
  double l1 = 0, l2 = 0, linf = 0;
};

// What a scene's solvers carry from one step to the next besides U (the history behind their
// initial guesses). Checkpoints store it, so that a restart continues bitwise: fields over the
// interior as in output_fields(), counts as named numbers.
struct SolverMemory {
  std::vector<io::FieldData> fields;
  std::vector<std::pair<std::string, double>> numbers;
};

class Scene {
 public:
  virtual ~Scene() = default;
  virtual Real stable_dt() const = 0;  // the largest step the scheme allows now
  // What set the last stable_dt(): the cell and the reason (None where the scene does not say).
  virtual StepLimit step_limit() const { return {}; }
  virtual void advance(Real dt) = 0;   // one step of size dt (dt <= stable_dt())
  virtual Diagnostics diagnostics() const = 0;
  virtual std::vector<io::FieldData> output_fields() const = 0;
  // Extra per-step numbers for history.csv (solver iterations, residuals); names fixed per scene.
  virtual std::vector<std::string> extra_columns() const { return {}; }
  virtual std::vector<double> extra_values() const { return {}; }

  // Scenes with an exact (or reference) solution report their error at the current time.
  virtual std::optional<ErrorNorms> error_vs_exact() const { return std::nullopt; }

  // Scene-specific bounds on the state (e.g. 0 <= phi <= Phi <= Phimax beyond a tolerance), run by
  // the time loop after every step besides its own non-finite check: empty if the state is
  // acceptable, else what is violated and where (cell, values). Keep it one reduction.
  virtual std::optional<std::string> check_state() const { return std::nullopt; }

  // Called after the interior of state().U was overwritten (restart from a checkpoint, rollback
  // to the last good state): refill the ghosts and anything else derived from U, so that the next
  // advance() is bitwise the one the original run made. Scenes that cannot do this yet keep the
  // default, which refuses (gf::InputError: a restart of such a scene is bad input).
  // Scenes with solver memory forget it here: after a rollback it belongs to discarded steps.
  virtual void refresh_ghosts();

  virtual SolverMemory solver_memory() const { return {}; }
  // The memory of a checkpoint (empty: continue without history, as after a rollback). Throws
  // gf::InputError when it does not fit the scene.
  virtual void restore_solver_memory(const SolverMemory&) {}

  const State& state() const { return state_; }
  State& state() { return state_; }

 protected:
  State state_;
};

// Copies component v of an Array4 (interior cells only) to a host vector in (k, j, i) order.
std::vector<double> interior_to_host(const Grid& grid, const Array4& U, int v);
// The inverse: host values in (k, j, i) order (grid.cells() of them) into component v's interior.
void host_to_interior(const Grid& grid, const std::vector<double>& values, const Array4& U, int v);
// The interior grid as the output layer describes it (2D: one layer with dz = dx).
io::GridInfo grid_info(const Grid& grid);
// The scene's output fields at its current time and step, ready for io::write_snapshot.
io::Snapshot snapshot_of(const Scene& scene);
// Mean, RMS and max of |numerical - exact| over equally sized cells.
ErrorNorms error_norms(const std::vector<double>& numerical, const std::vector<double>& exact);
// Copies an Array3 (with ghosts) interior to host in (k, j, i) order.
std::vector<double> interior_to_host(const Grid& grid, const Array3& a);

}  // namespace gf
