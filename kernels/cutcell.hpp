#pragma once
// Exact straight-cut geometry of one Cartesian cell cut by the drum wall: a circle with the
// granular material inside (level set ls = |x - c| - R, fluid where ls < 0).
//
// Rules, chosen so that every quantity follows from corner signs and exact edge crossings only:
// - a corner is fluid iff ls < -1e-13 R (a corner on the circle, to round-off, counts as wall);
// - an edge with both corners fluid has aperture 1, both wall 0 (even where the circle dips
//   through it near tangency: the cells on both sides then agree, the lost cap is O(h^3));
// - an edge with one fluid corner is cut at the analytic crossing with the circle;
// - the wall is the straight segment between the crossings, the fluid region the cell clipped
//   by it. The wall vector is taken from the apertures, so
//   sum_faces(aperture * face length * face normal) + wall_len * wall normal = 0 to round-off.
#include "kernels/math.hpp"

namespace gf {

struct CircleWall {
  Real xc, yc, R;
};

// Per-cell moments. Apertures: fluid length / face length. Normal: unit, out of the fluid into
// the wall ((0, 0) when wall_len = 0). Centroids in absolute coordinates.
struct CutCellGeom {
  Real kappa;
  Real ax_lo, ax_hi, ay_lo, ay_hi;
  Real wall_len;
  Real wnx, wny;
  Real wcx, wcy;
  Real vcx, vcy;
};

KOKKOS_INLINE_FUNCTION Real circle_level_set(const CircleWall& w, Real x, Real y) {
  return kmath::sqrt(sqr(x - w.xc) + sqr(y - w.yc)) - w.R;
}

// A corner on the circle counts as wall, also when round-off puts it a few ulps inside: a grid whose
// vertices lie on the circle (R = 5 h: the (3, 4, 5) vertices of a 16x16 tumbler) otherwise got cells
// of kappa 5e-31 with apertures 1e-15 of pure noise, and lost mass at 3e-7 within 0.01 s.
KOKKOS_INLINE_FUNCTION bool is_fluid_point(const CircleWall& w, Real x, Real y) {
  return circle_level_set(w, x, y) < -Real(1e-13) * w.R;
}

// Half length of the chord the circle cuts from a grid line at distance d from the centre;
// (R - d)(R + d) keeps it accurate near tangency. 0 when the line misses the circle.
KOKKOS_INLINE_FUNCTION Real circle_half_chord(const CircleWall& w, Real d) {
  const Real ad = kmath::fabs(d);
  return safe_sqrt((w.R - ad) * (w.R + ad));
}

// Aperture of an edge [t_lo, t_hi] along a grid line whose chord with the circle is
// [tc - half_chord, tc + half_chord]. The fluid part is adjacent to the fluid corner, so the
// crossing is the chord end on the far side of that corner.
KOKKOS_INLINE_FUNCTION Real edge_aperture(bool fluid_lo, bool fluid_hi, Real t_lo, Real t_hi, Real tc,
                                          Real half_chord) {
  if (fluid_lo == fluid_hi) return fluid_lo ? Real(1) : Real(0);
  const Real len = t_hi - t_lo;
  const Real a = fluid_lo ? (tc + half_chord - t_lo) / len : (t_hi - (tc - half_chord)) / len;
  return clamp(a, Real(0), Real(1));
}

// Aperture of the x-face at x spanning [ylo, yhi].
KOKKOS_INLINE_FUNCTION Real x_face_aperture(const CircleWall& w, Real x, Real ylo, Real yhi) {
  return edge_aperture(is_fluid_point(w, x, ylo), is_fluid_point(w, x, yhi), ylo, yhi, w.yc,
                       circle_half_chord(w, x - w.xc));
}

// Aperture of the y-face at y spanning [xlo, xhi].
KOKKOS_INLINE_FUNCTION Real y_face_aperture(const CircleWall& w, Real y, Real xlo, Real xhi) {
  return edge_aperture(is_fluid_point(w, xlo, y), is_fluid_point(w, xhi, y), xlo, xhi, w.xc,
                       circle_half_chord(w, y - w.yc));
}

// Geometry of the cell [xlo, xhi] x [ylo, yhi].
KOKKOS_INLINE_FUNCTION CutCellGeom cut_cell_geometry(const CircleWall& w, Real xlo, Real xhi, Real ylo,
                                                     Real yhi) {
  const Real hx = xhi - xlo, hy = yhi - ylo;
  const Real xm = xlo + Real(0.5) * hx, ym = ylo + Real(0.5) * hy;

  CutCellGeom g;
  g.ax_lo = x_face_aperture(w, xlo, ylo, yhi);
  g.ax_hi = x_face_aperture(w, xhi, ylo, yhi);
  g.ay_lo = y_face_aperture(w, ylo, xlo, xhi);
  g.ay_hi = y_face_aperture(w, yhi, xlo, xhi);
  g.wall_len = 0;
  g.wnx = g.wny = 0;
  g.wcx = xm;
  g.wcy = ym;
  g.vcx = xm;
  g.vcy = ym;

  // Corners counter-clockwise from (xlo, ylo), relative to the first fluid corner r: exact, and
  // tiny polygons near r keep their relative precision.
  const bool fluid[4] = {is_fluid_point(w, xlo, ylo), is_fluid_point(w, xhi, ylo), is_fluid_point(w, xhi, yhi),
                         is_fluid_point(w, xlo, yhi)};
  const int nfluid = int(fluid[0]) + int(fluid[1]) + int(fluid[2]) + int(fluid[3]);
  if (nfluid == 0) {
    g.kappa = 0;
    return g;
  }
  if (nfluid == 4) {
    g.kappa = 1;
    return g;
  }
  const int r = fluid[0] ? 0 : (fluid[1] ? 1 : (fluid[2] ? 2 : 3));
  const Real ux[4] = {0, hx, hx, 0}, uy[4] = {0, 0, hy, hy};  // corners from (xlo, ylo)
  Real cx[4], cy[4];
  for (int c = 0; c < 4; ++c) {
    cx[c] = ux[c] - ux[r];
    cy[c] = uy[c] - uy[r];
  }
  const Real rx = xlo + ux[r], ry = ylo + uy[r];
  // Edge e runs from corner e to corner e+1; its aperture, measured from its fluid corner.
  const Real aperture[4] = {g.ay_lo, g.ax_hi, g.ay_hi, g.ax_lo};

  // Fluid polygon: fluid corners and crossings in counter-clockwise order (at most 6 vertices,
  // 6 only for the saddle configuration). A crossing leaving the fluid starts a wall segment.
  Real px[6], py[6];
  bool exits[6];
  int nv = 0;
  for (int e = 0; e < 4; ++e) {
    const int s = e, t = (e + 1) % 4;
    if (fluid[s]) {
      px[nv] = cx[s];
      py[nv] = cy[s];
      exits[nv] = false;
      ++nv;
    }
    if (fluid[s] != fluid[t]) {
      const int in = fluid[s] ? s : t, out = fluid[s] ? t : s;
      px[nv] = cx[in] + aperture[e] * (cx[out] - cx[in]);
      py[nv] = cy[in] + aperture[e] * (cy[out] - cy[in]);
      exits[nv] = fluid[s];
      ++nv;
    }
  }

  Real a2 = 0, mx = 0, my = 0;  // twice the area, and 6 * area * centroid
  Real seg_len = 0, sx = 0, sy = 0;
  for (int v = 0; v < nv; ++v) {
    const int u = (v + 1) % nv;
    const Real cross = px[v] * py[u] - px[u] * py[v];
    a2 += cross;
    mx += (px[v] + px[u]) * cross;
    my += (py[v] + py[u]) * cross;
    if (exits[v]) {
      const Real l = kmath::sqrt(sqr(px[u] - px[v]) + sqr(py[u] - py[v]));
      seg_len += l;
      sx += l * Real(0.5) * (px[v] + px[u]);
      sy += l * Real(0.5) * (py[v] + py[u]);
    }
  }
  g.kappa = clamp(Real(0.5) * a2 / (hx * hy), Real(0), Real(1));
  if (a2 > 0) {
    g.vcx = clamp(rx + mx / (Real(3) * a2), xlo, xhi);
    g.vcy = clamp(ry + my / (Real(3) * a2), ylo, yhi);
  }
  if (seg_len > 0) {
    g.wcx = rx + sx / seg_len;
    g.wcy = ry + sy / seg_len;
  }

  // Wall vector closes the face sum exactly; for one straight segment |W| is its length.
  const Real wx = (g.ax_lo - g.ax_hi) * hy, wy = (g.ay_lo - g.ay_hi) * hx;
  g.wall_len = kmath::sqrt(wx * wx + wy * wy);
  if (g.wall_len > 0) {
    g.wnx = wx / g.wall_len;
    g.wny = wy / g.wall_len;
  }
  return g;
}

}  // namespace gf
