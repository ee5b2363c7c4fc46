#pragma once
// What the stages of the all-speed pressure step share (flow_allspeed.cpp, flow_pressure_newton.cpp):
// the faces of the interior with their apertures, and the cells' shares of the face impulses.
#include "kernels/allspeed.hpp"
#include "kernels/reconstruct.hpp"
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
  bool masked = false;   // pressure_faces: only the faces of the pressure solve are open
  Array3 mx, my;

  // Is the low face of cell (j, i) in direction d a plane wall?
  KOKKOS_INLINE_FUNCTION bool wall_face(int d, int j, int i) const {
    if (d == 0) return (i == il && wall_lo[0]) || (i == iu && wall_hi[0]);
    return (j == jl && wall_lo[1]) || (j == ju && wall_hi[1]);
  }
  // Open fraction of the low face of (k, j, i) in direction d: 0 at a wall.
  KOKKOS_INLINE_FUNCTION Real aperture(int d, int k, int j, int i) const {
    if (wall_face(d, j, i)) return 0;
    const Real open = masked ? (d == 0 ? mx(k, j, i) : my(k, j, i)) : Real(1);
    return eb ? open * (d == 0 ? ax(k, j, i) : ay(k, j, i)) : open;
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
  Faces f{g.ng, g.ng + g.nx, g.ng, g.ng + g.ny, {false, false}, {false, false}, s.drum, eb.kappa, eb.ax, eb.ay,
          false, Array3(), Array3()};
  for (int d = 0; d < 2; ++d) {
    f.wall_lo[d] = s.bc.lo[d] == BoundaryKind::Wall;
    f.wall_hi[d] = s.bc.hi[d] == BoundaryKind::Wall;
  }
  return f;
}

// The faces the pressure solve couples: the explicit ones (mask 0) closed as a wall is.
inline Faces pressure_faces(const FlowSetup& s, const EBGeometry& eb, const Array3& Mx, const Array3& My) {
  Faces f = plane_faces(s, eb);
  f.masked = true;
  f.mx = Mx;
  f.my = My;
  return f;
}

// The MUSCL stencil of the low face of (k, j, i) in direction d: cells ll, l (left), (j, i) and r.
// A covered outer cell (drum) is replaced by its inner one: one-sided, its slope zero, as in the
// explicit reconstruction.
struct FaceStencil {
  int jll, ill, jl, il, jr, ir;
};
KOKKOS_INLINE_FUNCTION FaceStencil face_stencil(const Faces& f, int d, int k, int j, int i) {
  FaceStencil s{d == 0 ? j : j - 2, d == 0 ? i - 2 : i, d == 0 ? j : j - 1, d == 0 ? i - 1 : i,
                d == 0 ? j : j + 1, d == 0 ? i + 1 : i};
  if (f.eb && !(f.kappa(k, s.jll, s.ill) > 0)) {
    s.jll = s.jl;
    s.ill = s.il;
  }
  if (f.eb && !(f.kappa(k, s.jr, s.ir) > 0)) {
    s.jr = j;
    s.ir = i;
  }
  return s;
}

// Cell (k, j, i) of the primitives W in the normal frame of direction d, with the pressure p (the
// stages read it from W or from the pressure unknown).
KOKKOS_INLINE_FUNCTION CellPrim face_prim(const Array4& W, int d, int k, int j, int i, Real p) {
  return {W(wPhi, k, j, i), W(wUx + d, k, j, i), W(wUx + 1 - d, k, j, i), W(wT, k, j, i), W(wC, k, j, i), p};
}

// Ghost parity of two scalar fields (the pressure and its T; the segregation shares): no sign flips.
inline MirrorParity scalar_parity() {
  MirrorParity m;
  m.nvar = 2;
  for (auto& d : m.sign) d[0] = d[1] = 1;
  return m;
}

// Faces of direction d: the low faces of the interior cells plus the last high face.
inline Box face_box(const Grid& g, int d) {
  Box b = g.interior();
  if (d == 0) ++b.iu;
  else ++b.ju;
  return b;
}

// Which of a cell's faces count in a sum over its faces.
enum class FaceSet { All, Implicit, Explicit };

// The acceleration of the momentum density of cell (k, j, i) from its open faces (a wall carries
// none: it holds the material through the mass flux it stops). Faces of the pressure solve (Mx, My
// = 1): the cell's share of the face's impulse A, in proportion to mass. The others: its own push,
// A as the face's left cell, B as its right (kernels/allspeed.hpp), per unit cell volume.
KOKKOS_INLINE_FUNCTION void cell_acceleration(const Array4& W, const Array3& Ax, const Array3& Ay, const Array3& Bx,
                                              const Array3& By, const Array3& Mx, const Array3& My, const Faces& f,
                                              const FaceSet set, const int k, const int j, const int i, Real& ax,
                                              Real& ay) {
  const Real Phi = W(wPhi, k, j, i), kap = f.volume(k, j, i);
  // side s = -1: the cell is the face's right cell; s = +1: its left cell.
  const auto part = [&](const Array3& A, const Array3& B, const Array3& M, int d, int s) {
    const int jf = d == 1 && s > 0 ? j + 1 : j, i_f = d == 0 && s > 0 ? i + 1 : i;
    const int jo = d == 1 ? j + s : j, io = d == 0 ? i + s : i;
    const bool implicit = M(k, jf, i_f) > 0;
    if ((set == FaceSet::Implicit && !implicit) || (set == FaceSet::Explicit && implicit)) return Real(0);
    const Real ap = f.aperture(d, k, jf, i_f);
    if (implicit) return ap * A(k, jf, i_f) * impulse_share(Phi, kap, W(wPhi, k, jo, io), f.volume(k, jo, io));
    return kap > 0 ? ap * (s > 0 ? A(k, jf, i_f) : B(k, jf, i_f)) / kap : Real(0);
  };
  ax = part(Ax, Bx, Mx, 0, -1) + part(Ax, Bx, Mx, 0, 1);
  ay = part(Ay, By, My, 1, -1) + part(Ay, By, My, 1, 1);
}

}  // namespace gf::allspeed
