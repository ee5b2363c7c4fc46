#include "physics/scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/errors.hpp"

namespace gf {

void Scene::refresh_ghosts() {
  throw InputError("this scene cannot be restored from a checkpoint (it does not implement refresh_ghosts)");
}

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

void host_to_interior(const Grid& grid, const std::vector<double>& values, const Array4& U, int v) {
  if (values.size() != size_t(grid.cells())) throw std::logic_error("host_to_interior: wrong number of values");
  Kokkos::View<const double***, Kokkos::LayoutRight, HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> h(
      values.data(), grid.nz, grid.ny, grid.nx);
  Array3 tmp("interior_copy", grid.nz, grid.ny, grid.nx);
  Kokkos::deep_copy(tmp, h);
  const int gk = grid.ngz(), g = grid.ng;
  par_for("host_to_interior", Box{0, grid.nz, 0, grid.ny, 0, grid.nx},
          KOKKOS_LAMBDA(const int k, const int j, const int i) { U(v, k + gk, j + g, i + g) = tmp(k, j, i); });
}

io::GridInfo grid_info(const Grid& g) {
  io::GridInfo gi;
  gi.nx = g.nx;
  gi.ny = g.ny;
  gi.nz = g.nz;
  gi.x0 = g.x0;
  gi.y0 = g.y0;
  gi.z0 = g.z0;
  gi.dx = g.dx;
  gi.dy = g.dy;
  gi.dz = g.nz > 1 ? g.dz : g.dx;
  return gi;
}

io::Snapshot snapshot_of(const Scene& scene) {
  io::Snapshot snap;
  snap.grid = grid_info(scene.state().grid);
  snap.time = scene.state().time;
  snap.step = scene.state().step;
  snap.fields = scene.output_fields();
  return snap;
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
