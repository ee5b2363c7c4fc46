#include "physics/scene.hpp"

#include <algorithm>
#include <cmath>

namespace gf {

namespace {
template <class View, class Get>
std::vector<double> gather(const Grid& grid, const View&, Get get) {
  Array3 tmp("interior_copy", grid.nz, grid.ny, grid.nx);
  const int gk = grid.ngz(), g = grid.ng;
  par_for("interior_to_host", Box{0, grid.nz, 0, grid.ny, 0, grid.nx},
          KOKKOS_LAMBDA(const int k, const int j, const int i) { tmp(k, j, i) = get(k + gk, j + g, i + g); });
  auto h = Kokkos::create_mirror_view_and_copy(HostSpace(), tmp);
  return std::vector<double>(h.data(), h.data() + h.size());
}
}  // namespace

std::vector<double> interior_to_host(const Grid& grid, const Array4& U, int v) {
  return gather(grid, U, KOKKOS_LAMBDA(int k, int j, int i) { return U(v, k, j, i); });
}

std::vector<double> interior_to_host(const Grid& grid, const Array3& a) {
  return gather(grid, a, KOKKOS_LAMBDA(int k, int j, int i) { return a(k, j, i); });
}

ErrorNorms error_norms(const std::vector<double>& numerical, const std::vector<double>& exact) {
  ErrorNorms e;
  for (size_t m = 0; m < exact.size(); ++m) {
    const double d = std::abs(numerical[m] - exact[m]);
    e.l1 += d;
    e.l2 += d * d;
    e.linf = std::max(e.linf, d);
  }
  const double n = exact.empty() ? 1.0 : double(exact.size());
  e.l1 /= n;
  e.l2 = std::sqrt(e.l2 / n);
  return e;
}

}  // namespace gf
