#pragma once
// Cheap checks of a conserved state, run after every step: one reduction finds the first interior
// cell where a condition holds; only the (rare) failure path copies that cell to the host to say
// what is wrong there.
#include <climits>
#include <optional>
#include <string>

#include "mesh/fields.hpp"

namespace gf {

// Interior cell indices, 0-based (ghosts not counted).
struct CellIndex {
  int i = 0, j = 0, k = 0;
};

// The first interior cell (k slowest, i fastest) where bad(k, j, i) holds; bad takes array indices
// (ghosts included), as every kernel does.
template <class Pred>
std::optional<CellIndex> first_cell_where(const char* label, const Grid& grid, const Pred& bad) {
  const Box b = grid.interior();
  const long long nx = grid.nx, ny = grid.ny;
  long long first = LLONG_MAX;
  par_reduce(label, b, KOKKOS_LAMBDA(const int k, const int j, const int i, long long& m) {
    if (!bad(k, j, i)) return;
    const long long n = ((k - b.kl) * ny + (j - b.jl)) * nx + (i - b.il);
    if (n < m) m = n;
  }, Kokkos::Min<long long>(first));
  if (first == LLONG_MAX) return std::nullopt;
  CellIndex c;
  c.i = int(first % nx);
  c.j = int((first / nx) % ny);
  c.k = int(first / (nx * ny));
  return c;
}

// How many interior cells satisfy bad(k, j, i) (for the failure message only).
template <class Pred>
long long count_cells_where(const char* label, const Grid& grid, const Pred& bad) {
  long long n = 0;
  par_reduce(label, grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, long long& s) {
    if (bad(k, j, i)) ++s;
  }, Kokkos::Sum<long long>(n));
  return n;
}

// "cell i = 3, j = 5, k = 0 (x = 0.05, y = 0.08): Phi = nan, phi = 0.2": every conserved component
// of the cell under its StateLayout name (vector components as name[x], name[y], name[z]).
std::string describe_cell(const State& state, const CellIndex& cell);

// Empty when every conserved component of every interior cell is finite; otherwise names the first
// bad cell, its values and how many cells are bad.
std::optional<std::string> find_non_finite(const State& state);

// The same check fused with a copy of the interior of state.U into `save` (same extents as U), in
// one pass over the state: the time loop keeps two such buffers and trusts one only after its
// check passed, which makes keeping the last good state nearly free.
std::optional<std::string> find_non_finite_and_save(const State& state, const Array4& save);

}  // namespace gf
