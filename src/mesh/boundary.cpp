#include "mesh/boundary.hpp"

#include <stdexcept>

namespace gf {

BoundaryKind parse_boundary_kind(const std::string& s) {
  if (s == "periodic") return BoundaryKind::Periodic;
  if (s == "wall") return BoundaryKind::Wall;
  if (s == "outflow") return BoundaryKind::Outflow;
  throw std::invalid_argument("unknown boundary kind '" + s + "'");
}

const char* to_string(BoundaryKind k) {
  switch (k) {
    case BoundaryKind::Periodic: return "periodic";
    case BoundaryKind::Wall: return "wall";
    case BoundaryKind::Outflow: return "outflow";
  }
  return "?";
}

MirrorParity mirror_parity(const StateLayout& layout) {
  MirrorParity p;
  p.nvar = layout.nvar();
  for (int d = 0; d < 3; ++d)
    for (int v = 0; v < kMaxVars; ++v) p.sign[d][v] = 1;
  for (const auto& f : layout.fields())
    if (f.vector)
      for (int c = 0; c < f.ncomp && c < 3; ++c) p.sign[c][f.first + c] = -1;
  return p;
}

namespace {

// Source index of ghost index g (outside [lo, lo+n)) for each boundary kind.
KOKKOS_INLINE_FUNCTION int ghost_source(int g, int lo, int n, BoundaryKind kind, bool low_side) {
  switch (kind) {
    case BoundaryKind::Periodic: return low_side ? g + n : g - n;
    case BoundaryKind::Wall: return low_side ? 2 * lo - 1 - g : 2 * (lo + n) - 1 - g;
    case BoundaryKind::Outflow:
    default: return low_side ? lo : lo + n - 1;
  }
}

// One direction d of the sweep: ghosts of both sides, all components.
void fill_direction(const Grid& grid, int d, const Boundaries& bc, const MirrorParity& parity, const Array4& U) {
  const int ng = d == 2 ? grid.ngz() : grid.ng;
  if (ng == 0) return;
  const int n = d == 0 ? grid.nx : (d == 1 ? grid.ny : grid.nz);
  const int lo = ng;
  const int nvar = parity.nvar;
  // Transverse ranges: x sweep over interior j,k; y sweep over all i (already filled) and interior k.
  const Box interior = grid.interior();
  for (int side = 0; side < 2; ++side) {
    const bool low = side == 0;
    const BoundaryKind kind = low ? bc.lo[d] : bc.hi[d];
    MirrorParity par = parity;
    const bool mirror = kind == BoundaryKind::Wall;
    const int g0 = low ? 0 : lo + n;
    Box b = d == 0   ? Box{interior.kl, interior.ku, interior.jl, interior.ju, g0, g0 + ng}
            : d == 1 ? Box{interior.kl, interior.ku, g0, g0 + ng, 0, grid.ni()}
                     : Box{g0, g0 + ng, 0, grid.nj(), 0, grid.ni()};
    par_for("fill_ghosts", b, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      int sk = k, sj = j, si = i;
      if (d == 0) si = ghost_source(i, lo, n, kind, low);
      if (d == 1) sj = ghost_source(j, lo, n, kind, low);
      if (d == 2) sk = ghost_source(k, lo, n, kind, low);
      for (int v = 0; v < nvar; ++v) {
        const Real s = mirror ? par.sign[d][v] : Real(1);
        U(v, k, j, i) = s * U(v, sk, sj, si);
      }
    });
  }
}

}  // namespace

void fill_ghosts(const Grid& grid, const Boundaries& bc, const MirrorParity& parity, const Array4& U) {
  Kokkos::Profiling::pushRegion("fill_ghosts");
  for (int d = 0; d < 3; ++d) fill_direction(grid, d, bc, parity, U);
  Kokkos::Profiling::popRegion();
}

}  // namespace gf
