#pragma once
// Shared by every benchmark: the grid sizes (tiny ones only in smoke mode), the rate counters and a
// periodic square grid. Counters are per second of wall time of the timed loop; bytes are each
// kernel's compulsory traffic (every array read or written once, STREAM convention: no
// write-allocate), counted in a comment next to each benchmark.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>

#include "mesh/grid.hpp"

namespace gf::bench {

// GRANFLOW_BENCH_SMOKE=1: register 16 and 32 only, so CI runs every benchmark once in seconds.
inline bool smoke_mode() {
  const char* s = std::getenv("GRANFLOW_BENCH_SMOKE");
  return s != nullptr && std::strcmp(s, "1") == 0;
}

// Square grids n x n: 128^2 .. 2048^2 (the range), or the smoke sizes.
inline void grid_sizes(benchmark::internal::Benchmark* b) {
  b->ArgName("n");
  if (smoke_mode()) {
    b->Arg(16)->Arg(32);
  } else {
    for (int n = 128; n <= 2048; n *= 2) b->Arg(n);
  }
}

inline void set_rates(benchmark::State& state, double cells, double bytes_per_cell) {
  state.counters["cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_s"] =
      benchmark::Counter(cells * bytes_per_cell, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_cell"] = bytes_per_cell;
}

// Periodic unit square with n x n interior cells and 2 ghost layers.
inline Grid square_grid(int n) {
  Grid g;
  g.nx = n;
  g.ny = n;
  g.dx = 1.0 / n;
  g.dy = 1.0 / n;
  return g;
}

}  // namespace gf::bench
