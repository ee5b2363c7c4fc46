#pragma once
// Ghost-cell filling behind one interface. Plane boundaries are periodic, mirror walls or outflow;
// the drum's embedded wall acts through cut-cell geometry instead, and a future MPI halo exchange
// replaces the periodic copy across ranks: both extend fill_ghosts, callers stay unchanged.
#include <string>

#include "mesh/fields.hpp"

namespace gf {

enum class BoundaryKind : int { Periodic = 0, Wall = 1, Outflow = 2 };

BoundaryKind parse_boundary_kind(const std::string& s);  // "periodic" | "wall" | "outflow"
const char* to_string(BoundaryKind k);

struct Boundaries {
  BoundaryKind lo[3] = {BoundaryKind::Periodic, BoundaryKind::Periodic, BoundaryKind::Periodic};
  BoundaryKind hi[3] = {BoundaryKind::Periodic, BoundaryKind::Periodic, BoundaryKind::Periodic};
};

// Sign of each component under a mirror across a plane normal to direction d: the d-component of
// every vector field flips, everything else is even.
struct MirrorParity {
  int nvar = 0;
  Real sign[3][kMaxVars] = {};
};
MirrorParity mirror_parity(const StateLayout& layout);

// Fills all ghost layers of U (x sweep first, then y over the x-filled rows, so corners are set).
void fill_ghosts(const Grid& grid, const Boundaries& bc, const MirrorParity& parity, const Array4& U);

}  // namespace gf
