#include "mesh/embedded_boundary.hpp"

#include "core/errors.hpp"

namespace gf {

namespace {

// Face coordinates: the one expression both cells of a face use, so shared edges are
// evaluated on bitwise equal inputs.
KOKKOS_INLINE_FUNCTION Real face_x(const Grid& g, int i) { return g.x0 + Real(i - g.ng) * g.dx; }
KOKKOS_INLINE_FUNCTION Real face_y(const Grid& g, int j) { return g.y0 + Real(j - g.ng) * g.dy; }

}  // namespace

EBGeometry build_circle_geometry(const Grid& grid, CircleWall wall) {
  if (!(wall.R > 0)) throw InputError("drum wall: radius must be positive");
  if (!(grid.dx > 0) || !(grid.dy > 0)) throw InputError("drum wall: grid spacing must be positive");
  const int nk = grid.nk(), nj = grid.nj(), ni = grid.ni();
  EBGeometry eb;
  eb.kappa = Array3("eb_kappa", nk, nj, ni);
  eb.wall_len = Array3("eb_wall_len", nk, nj, ni);
  eb.wnx = Array3("eb_wnx", nk, nj, ni);
  eb.wny = Array3("eb_wny", nk, nj, ni);
  eb.wcx = Array3("eb_wcx", nk, nj, ni);
  eb.wcy = Array3("eb_wcy", nk, nj, ni);
  eb.vcx = Array3("eb_vcx", nk, nj, ni);
  eb.vcy = Array3("eb_vcy", nk, nj, ni);
  eb.ax = Array3("eb_ax", nk, nj, ni + 1);
  eb.ay = Array3("eb_ay", nk, nj + 1, ni);

  const Grid g = grid;
  const EBGeometry e = eb;
  par_for("eb_cell_geometry", grid.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const CutCellGeom c = cut_cell_geometry(wall, face_x(g, i), face_x(g, i + 1), face_y(g, j), face_y(g, j + 1));
    e.kappa(k, j, i) = c.kappa;
    e.wall_len(k, j, i) = c.wall_len;
    e.wnx(k, j, i) = c.wnx;
    e.wny(k, j, i) = c.wny;
    e.wcx(k, j, i) = c.wcx;
    e.wcy(k, j, i) = c.wcy;
    e.vcx(k, j, i) = c.vcx;
    e.vcy(k, j, i) = c.vcy;
  });
  par_for("eb_x_face_apertures", Box{0, nk, 0, nj, 0, ni + 1}, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    e.ax(k, j, i) = x_face_aperture(wall, face_x(g, i), face_y(g, j), face_y(g, j + 1));
  });
  par_for("eb_y_face_apertures", Box{0, nk, 0, nj + 1, 0, ni}, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    e.ay(k, j, i) = y_face_aperture(wall, face_y(g, j), face_x(g, i), face_x(g, i + 1));
  });
  Kokkos::fence();
  return eb;
}

}  // namespace gf
