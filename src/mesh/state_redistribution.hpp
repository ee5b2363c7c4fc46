#pragma once
// Piecewise-constant state redistribution (Berger & Giuliani, JCP 2021) for small cut cells.
//
// After an explicit update with a time step set by full cells, every cut cell with kappa < 1/2
// is merged with neighbours chosen along the wall normal (x, y, then the diagonal: "normal
// merging") into a neighbourhood M_i of volume sum(kappa) >= 1/2; every other fluid cell is its
// own neighbourhood. With N_j the number of neighbourhoods containing cell j,
//   Qhat_i = sum_{j in M_i} (kappa_j / N_j) U_j / Vhat_i,   Vhat_i = sum_{j in M_i} kappa_j / N_j,
//   U_j   <- (1 / N_j) sum_{i : j in M_i} Qhat_i,
// a convex combination that conserves sum(kappa U) and keeps every value within the range of
// the neighbourhoods containing it. Neighbourhoods stay inside the interior box and in one k
// plane (the drum is a cylinder along z); ghost and covered cells are left untouched.
#include "kernels/types.hpp"
#include "mesh/embedded_boundary.hpp"
#include "mesh/grid.hpp"

namespace gf {

// Neighbourhood of a cell as a bitmask over its 3x3 block of (j, i) offsets in [-1, 1].
KOKKOS_INLINE_FUNCTION constexpr int srd_bit(int di, int dj) { return 1 << ((dj + 1) * 3 + (di + 1)); }

class StateRedistribution {
 public:
  static constexpr Real kTargetVolume = 0.5;  // merged neighbourhood volume, in full cells

  // Builds the neighbourhoods on device. Throws InputError when a small cell cannot reach the
  // target volume inside the interior (wall touching the domain edge, or far too coarse a grid).
  StateRedistribution(const Grid& grid, const EBGeometry& eb);

  // Redistributes components [0, nvar) of U (nvar, nk, nj, ni) in place.
  void apply(Array4 U, int nvar) const;

  // Read-only neighbourhood data, for diagnostics and tests.
  IArray3 neighbourhood_masks() const { return nbhd_; }  // srd_bit set for each member; 0: covered
  Array3 overlap_counts() const { return nrs_; }         // N_j (0 on covered and non-interior cells)
  Array3 weighted_volumes() const { return vhat_; }      // Vhat_i

 private:
  Grid grid_;
  Array3 kappa_;
  IArray3 nbhd_;
  Array3 nrs_;
  Array3 vhat_;
  mutable Array4 qhat_;  // scratch: neighbourhood averages, grown on demand
};

}  // namespace gf
