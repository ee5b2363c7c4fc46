// STREAM triad a = b + s c in the same binary as the kernels: the bandwidth every kernel's bytes/s
// is divided by, measured in the same run on the same thread count.
#include "kernels/types.hpp"
#include "perf/bench_common.hpp"

namespace {

// Arrays of 2 n^2 doubles: the size of a two-component state on an n^2 grid, so each kernel is
// compared with a triad of about its own working set. Traffic: read b, c, write a = 24 B per entry,
// 48 B per grid cell.
void stream_triad(benchmark::State& state) {
  const int n = int(state.range(0));
  const int len = 2 * n * n;
  gf::Array1 a("triad_a", len), b("triad_b", len), c("triad_c", len);
  Kokkos::deep_copy(b, 1.0);
  Kokkos::deep_copy(c, 2.0);
  const gf::Real s = 3;
  const auto policy = Kokkos::RangePolicy<gf::ExecSpace, Kokkos::IndexType<int>>(0, len);
  for (auto _ : state) {
    Kokkos::parallel_for("stream_triad", policy, KOKKOS_LAMBDA(const int m) { a(m) = b(m) + s * c(m); });
    Kokkos::fence();
  }
  gf::bench::set_rates(state, double(n) * n, 48.0);
}
BENCHMARK(stream_triad)->Apply(gf::bench::grid_sizes)->UseRealTime();

}  // namespace
