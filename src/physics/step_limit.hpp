#pragma once
// What set a time step: the reason and the cell, for the progress line and history.csv. A scheme's
// stable-step reduction carries both in one built-in MaxLoc over the cells' rates: the location is
// the interior cell's index times kStepReasons plus the reason.
#include "mesh/grid.hpp"

namespace gf {

enum class StepReason : int {
  None = 0,      // nothing limits the step (a bed at rest)
  Advection,     // |u| / h of the material
  WallSpeed,     // a cut cell carried at the drum wall's speed
  KineticSound,  // the implicit step's explicit kinetic sound speed G sqrt(T)
  Sound,         // the explicit scheme's full sound speed
  Acceleration,  // the speed the net acceleration adds within the step
  Gravity,       // the explicit scheme's gravity term (no one cell)
  Segregation,   // the explicit scheme's segregation wave S0 sqrt(T) |g|
  DtMax,         // time.dt_max
};
constexpr int kStepReasons = 9;

// Short names for the progress line ("advection", "kinetic sound G sqrt(T)", ...).
inline const char* step_reason_name(const StepReason r) {
  switch (r) {
    case StepReason::Advection: return "advection |u|";
    case StepReason::WallSpeed: return "wall speed";
    case StepReason::KineticSound: return "kinetic sound G sqrt(T)";
    case StepReason::Sound: return "sound speed";
    case StepReason::Acceleration: return "acceleration";
    case StepReason::Gravity: return "gravity";
    case StepReason::Segregation: return "segregation";
    case StepReason::DtMax: return "dt_max";
    default: return "none";
  }
}

// The limiting cell's interior indices (0-based; -1: no cell) and the reason.
struct StepLimit {
  StepReason reason = StepReason::None;
  int i = -1, j = -1, k = -1;
};

using RateLoc = Kokkos::MaxLoc<Real, int>;

// Offers cell (k, j, i)'s rate with its reason to the reduction.
KOKKOS_INLINE_FUNCTION void offer_rate(RateLoc::value_type& acc, const Grid& g, const int k, const int j,
                                       const int i, const Real rate, const StepReason reason) {
  if (!(rate > acc.val)) return;
  acc.val = rate;  // interior indices from the grid's ghost widths (Grid::interior() is host code)
  acc.loc = (((k - g.ngz()) * g.ny + (j - g.ng)) * g.nx + (i - g.ng)) * kStepReasons + int(reason);
}

// The reduction's result: which cell and why (None where no cell offered a positive rate).
inline StepLimit decode_step_limit(const Grid& g, const RateLoc::value_type& v) {
  StepLimit s;
  if (!(v.val > 0)) return s;
  const int cell = v.loc / kStepReasons;
  s.reason = StepReason(v.loc % kStepReasons);
  s.i = cell % g.nx;
  s.j = (cell / g.nx) % g.ny;
  s.k = cell / (g.nx * g.ny);
  return s;
}

}  // namespace gf
