#pragma once
// What the stages of the all-speed pressure step share (flow_allspeed.cpp, flow_pressure_newton.cpp):
// the faces of the interior with their apertures, and the cells' shares of the face impulses.
#include "kernels/allspeed.hpp"
#include "mesh/boundary.hpp"
#include "mesh/embedded_boundary.hpp"
#include "physics/flow/flow_layout.hpp"
#include "physics/flow/flow_setup.hpp"

namespace gf::allspeed {

using namespace flow;

// Faces of the interior [il, iu) x [jl, ju): plane walls close a side, every other plane side is
// periodic (the builders reject outflow with the implicit step); with a drum, the cut-cell
// apertures close the faces the wall covers and the volume fractions scale the cells.
struct Faces {
  int il, iu, jl, ju;
  bool wall_lo[2], wall_hi[2];
  bool eb;
  Array3 kappa, ax, ay;  // with eb only

  // Is the low face of cell (j, i) in direction d a plane wall?
  KOKKOS_INLINE_FUNCTION bool wall_face(int d, int j, int i) const {
    if (d == 0) return (i == il && wall_lo[0]) || (i == iu && wall_hi[0]);
    return (j == jl && wall_lo[1]) || (j == ju && wall_hi[1]);
  }
  // Open fraction of the low face of (k, j, i) in direction d: 0 at a wall.
  KOKKOS_INLINE_FUNCTION Real aperture(int d, int k, int j, int i) const {
    if (wall_face(d, j, i)) return 0;
    return eb ? (d == 0 ? ax(k, j, i) : ay(k, j, i)) : Real(1);
  }
  // Aperture of the face of interior cell (j, i) on side s (-1, +1) of direction d.
  KOKKOS_INLINE_FUNCTION Real side_aperture(int d, int s, int k, int j, int i) const {
    return s < 0 ? aperture(d, k, j, i) : aperture(d, k, d == 1 ? j + 1 : j, d == 0 ? i + 1 : i);
  }
  KOKKOS_INLINE_FUNCTION Real volume(int k, int j, int i) const { return eb ? kappa(k, j, i) : Real(1); }
  // The interior neighbour of interior cell (j, i) across its face on side s (-1, +1) of direction
  // d, wrapped where periodic; false at a plane wall.
  KOKKOS_INLINE_FUNCTION bool neighbour(int d, int s, int j, int i, int& jn, int& in) const {
    jn = j;
    in = i;
    int& q = d == 0 ? in : jn;
    const int lo = d == 0 ? il : jl, hi = d == 0 ? iu : ju;
    q += s;
    if (q < lo) {
      if (wall_lo[d]) return false;
      q = hi - 1;
    } else if (q >= hi) {
      if (wall_hi[d]) return false;
      q = lo;
    }
    return true;
  }
};

inline Faces plane_faces(const FlowSetup& s, const EBGeometry& eb) {
  const Grid& g = s.grid;
  Faces f{g.ng, g.ng + g.nx, g.ng, g.ng + g.ny, {false, false}, {false, false}, s.drum, eb.kappa, eb.ax, eb.ay};
  for (int d = 0; d < 2; ++d) {
    f.wall_lo[d] = s.bc.lo[d] == BoundaryKind::Wall;
    f.wall_hi[d] = s.bc.hi[d] == BoundaryKind::Wall;
  }
  return f;
}

// Faces of direction d: the low faces of the interior cells plus the last high face.
inline Box face_box(const Grid& g, int d) {
  Box b = g.interior();
  if (d == 0) ++b.iu;
  else ++b.ju;
  return b;
}

// The acceleration of the momentum density of cell (k, j, i): its shares of its open faces'
// impulses (a wall carries none: it holds the material through the mass flux it stops).
KOKKOS_INLINE_FUNCTION void cell_acceleration(const Array4& W, const Array3& Ax, const Array3& Ay, const Faces& f,
                                              const int k, const int j, const int i, Real& ax, Real& ay) {
  const Real Phi = W(wPhi, k, j, i), kap = f.volume(k, j, i);
  const auto share = [&](int kk, int jj, int ii) { return impulse_share(Phi, kap, W(wPhi, kk, jj, ii), f.volume(kk, jj, ii)); };
  ax = f.aperture(0, k, j, i) * Ax(k, j, i) * share(k, j, i - 1) +
       f.aperture(0, k, j, i + 1) * Ax(k, j, i + 1) * share(k, j, i + 1);
  ay = f.aperture(1, k, j, i) * Ay(k, j, i) * share(k, j - 1, i) +
       f.aperture(1, k, j + 1, i) * Ay(k, j + 1, i) * share(k, j + 1, i);
}

}  // namespace gf::allspeed
