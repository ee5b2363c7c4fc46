#pragma once
// The matrix-free momentum operator of the implicit viscous solve: at one cell, the gradient of
// the discrete viscous energy E(u) that flow_viscous.hpp defines (face and node sums, the hourglass
// term, boundary weights). Device code for FlowViscousSolver only.
#include "kernels/math.hpp"
#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf::viscous_detail {

// Weight of face (or node line) f in [0, n] of a direction: half on walls and outflow boundaries
// (the dual cell of a boundary face is half a cell), the periodic wrap face counted once, at f = 0.
KOKKOS_INLINE_FUNCTION Real boundary_weight(int f, int n, bool periodic) {
  if (f < 0 || f > n) return 0;
  if (periodic) return f == n ? Real(0) : Real(1);
  return (f == 0 || f == n) ? Real(0.5) : Real(1);
}

// The viscosity of node (ia, jb) (the lower-left corner of cell (ia, jb)) in the symmetric form's node
// terms: the mean of its four cells, 0 where a node touching a covered cell drops out of E.
KOKKOS_INLINE_FUNCTION Real node_viscosity(const Array3& eta, const Array3& kappa, bool eb, int k, int jb, int ia) {
  if (eb && (kappa(k, jb, ia) <= 0 || kappa(k, jb, ia - 1) <= 0 || kappa(k, jb - 1, ia) <= 0 ||
             kappa(k, jb - 1, ia - 1) <= 0))
    return 0;
  return Real(0.25) * (eta(k, jb, ia) + eta(k, jb, ia - 1) + eta(k, jb - 1, ia) + eta(k, jb - 1, ia - 1));
}

// Face couplings of the preconditioner's scalar blocks. Symmetric form: the tangential coupling (u_x
// across y faces, u_y across x faces) is the node terms', whose viscosity is the mean of four cells;
// a face average misses a dense column's pull on the dilute face beside it (the V-cycle then saw the
// operator up to 7e3 times stiffer than itself at T_floor 1e-20 on the 24x24 drum). Normal
// coupling: the face terms' (factor 2 in the symmetric form), through the face's open aperture.
struct PreconditionerFaces {
  Array3 eta, kappa, ax, ay;
  Grid g;
  bool drum = false, node_x = false, node_y = false;
  Real fxn = 1, fyn = 1;
  KOKKOS_INLINE_FUNCTION Real x(int k, int j, int i) const {  // x face i (cells i-1, i)
    if (node_x)
      return Real(0.5) * (node_viscosity(eta, kappa, drum, k, j, i) + node_viscosity(eta, kappa, drum, k, j + 1, i)) *
             g.dy / g.dx;
    return fxn * Real(0.5) * (eta(k, j, i - 1) + eta(k, j, i)) * g.dy / g.dx * (drum ? ax(k, j, i) : Real(1));
  }
  KOKKOS_INLINE_FUNCTION Real y(int k, int j, int i) const {  // y face j (cells j-1, j)
    if (node_y)
      return Real(0.5) * (node_viscosity(eta, kappa, drum, k, j, i) + node_viscosity(eta, kappa, drum, k, j, i + 1)) *
             g.dx / g.dy;
    return fyn * Real(0.5) * (eta(k, j - 1, i) + eta(k, j, i)) * g.dx / g.dy * (drum ? ay(k, j, i) : Real(1));
  }
};

// Gradient of the discrete viscous energy (see flow_viscous.hpp) at one cell, velocity in V(0..1).
struct ViscousForce {
  Array4 V;
  Array3 eta;
  Grid g;
  bool symmetric;
  bool periodic[2];
  bool eb = false, homogeneous = true;
  bool coulomb = false;
  Array3 kappa, ax, ay, wall_w, wall_wt, wall_ux, wall_uy, wnx, wny;

  KOKKOS_INLINE_FUNCTION Real aperture(int d, int k, int j, int i) const {
    return eb ? (d == 0 ? ax(k, j, i) : ay(k, j, i)) : Real(1);
  }

  KOKKOS_INLINE_FUNCTION void operator()(int k, int j, int i, Real& fx, Real& fy) const {
    const Real vol = g.dx * g.dy, idx = 1 / g.dx, idy = 1 / g.dy;
    const Real normal_factor = symmetric ? Real(2) : Real(1);
    fx = 0;
    fy = 0;
    // A face between two ghost cells lies outside the domain and is not in E: the x faces of a ghost
    // row and the y faces of a ghost column count 0. (Counting them would double the first and last
    // columns' vertical coupling under periodic x and the first and last rows' horizontal one at
    // walls: no longer translation invariant, so an x-uniform bed would grow x-variation.)
    const bool row_inside = j >= g.ng && j < g.ng + g.ny, col_inside = i >= g.ng && i < g.ng + g.nx;
    for (int s = 0; s < 2; ++s) {
      const Real sgn = s == 0 ? Real(1) : Real(-1);
      // x-face between i+s-1 and i+s
      {
        const Real w = row_inside ? boundary_weight(i + s - g.ng, g.nx, periodic[0]) * aperture(0, k, j, i + s) : Real(0);
        if (w > 0) {
          const int il = i + s - 1, ir = i + s;
          const Real ef = Real(0.5) * (eta(k, j, il) + eta(k, j, ir));
          const Real dux = (V(0, k, j, ir) - V(0, k, j, il)) * idx, duy = (V(1, k, j, ir) - V(1, k, j, il)) * idx;
          fx += w * vol * normal_factor * ef * dux * sgn * idx;
          if (!symmetric) fy += w * vol * ef * duy * sgn * idx;
        }
      }
      // y-face between j+s-1 and j+s
      {
        const Real w = col_inside ? boundary_weight(j + s - g.ng, g.ny, periodic[1]) * aperture(1, k, j + s, i) : Real(0);
        if (w > 0) {
          const int jl = j + s - 1, jr = j + s;
          const Real ef = Real(0.5) * (eta(k, jl, i) + eta(k, jr, i));
          const Real dux = (V(0, k, jr, i) - V(0, k, jl, i)) * idy, duy = (V(1, k, jr, i) - V(1, k, jl, i)) * idy;
          fy += w * vol * normal_factor * ef * duy * sgn * idy;
          if (!symmetric) fx += w * vol * ef * dux * sgn * idy;
        }
      }
    }
    if (eb && wall_w(k, j, i) > 0) {  // friction with the moving drum wall
      const Real w = wall_w(k, j, i);
      const Real sx = V(0, k, j, i) - (homogeneous ? Real(0) : wall_ux(k, j, i));
      const Real sy = V(1, k, j, i) - (homogeneous ? Real(0) : wall_uy(k, j, i));
      if (coulomb) {  // w on the normal part, wall_wt on the tangential part
        const Real nx = wnx(k, j, i), ny = wny(k, j, i), wt = wall_wt(k, j, i);
        const Real sn = sx * nx + sy * ny;
        fx += w * sn * nx + wt * (sx - sn * nx);
        fy += w * sn * ny + wt * (sy - sn * ny);
      } else {
        fx += w * sx;
        fy += w * sy;
      }
    }
    if (!symmetric) return;
    // Nodes at the four corners: node (ia, jb) is the lower-left corner of cell (ia, jb).
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const int ia = i + a, jb = j + b;
        const Real w = boundary_weight(ia - g.ng, g.nx, periodic[0]) * boundary_weight(jb - g.ng, g.ny, periodic[1]);
        if (!(w > 0)) continue;
        // A node touching the wall region has viscosity 0: the wall term carries the friction there.
        const Real en = node_viscosity(eta, kappa, eb, k, jb, ia);
        if (!(en > 0)) continue;
        const Real dyux = (V(0, k, jb, ia) + V(0, k, jb, ia - 1) - V(0, k, jb - 1, ia) - V(0, k, jb - 1, ia - 1)) *
                          Real(0.5) * idy;
        const Real dxuy = (V(1, k, jb, ia) + V(1, k, jb - 1, ia) - V(1, k, jb, ia - 1) - V(1, k, jb - 1, ia - 1)) *
                          Real(0.5) * idx;
        const Real tau = w * vol * en * (dyux + dxuy);
        fx += tau * (b == 0 ? Real(1) : Real(-1)) * Real(0.5) * idy;
        fy += tau * (a == 0 ? Real(1) : Real(-1)) * Real(0.5) * idx;
        // Hourglass part: the node's two column (row) differences of u_x (u_y) may differ; their
        // mean above cannot see that, so a column-alternating u_x over a resting bed would cost
        // nothing. E gains w V eta/2 ((hg/2dy)^2 + (hg/2dx)^2), which makes the (Dy ux)^2 and
        // (Dx uy)^2 parts the compact face sums; linear fields and rigid rotation have hg = 0.
        const Real hgx = V(0, k, jb, ia) - V(0, k, jb - 1, ia) - V(0, k, jb, ia - 1) + V(0, k, jb - 1, ia - 1);
        const Real hgy = V(1, k, jb, ia) - V(1, k, jb - 1, ia) - V(1, k, jb, ia - 1) + V(1, k, jb - 1, ia - 1);
        const Real corner = a == b ? Real(1) : Real(-1);  // this cell's sign in hg
        fx += w * vol * en * hgx * corner * Real(0.25) * idy * idy;
        fy += w * vol * en * hgy * corner * Real(0.25) * idx * idx;
      }
  }
};

}  // namespace gf::viscous_detail
