#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kernels/cutcell.hpp"
#include "mesh/embedded_boundary.hpp"
#include "mesh/grid.hpp"
#include "mesh/state_redistribution.hpp"

namespace {

using gf::Real;
const Real kPi = 3.14159265358979323846;

// Square domain [-0.5, 0.5]^2 with n cells a side; the drum off-centre so nothing lines up.
gf::Grid unit_grid(int n) {
  gf::Grid g;
  g.nx = g.ny = n;
  g.ng = 2;
  g.x0 = g.y0 = -0.5;
  g.dx = g.dy = 1.0 / n;
  return g;
}
const gf::CircleWall kDrum{0.0123, -0.0217, 0.37};

struct HostEB {
  gf::Array3::HostMirror kappa, wall_len, wnx, wny, wcx, wcy, vcx, vcy, ax, ay;
};
HostEB to_host(const gf::EBGeometry& eb) {
  auto m = [](const gf::Array3& a) { return Kokkos::create_mirror_view_and_copy(gf::HostSpace(), a); };
  return {m(eb.kappa), m(eb.wall_len), m(eb.wnx), m(eb.wny), m(eb.wcx), m(eb.wcy),
          m(eb.vcx),   m(eb.vcy),      m(eb.ax),  m(eb.ay)};
}

Real face_x(const gf::Grid& g, int i) { return g.x0 + Real(i - g.ng) * g.dx; }
Real face_y(const gf::Grid& g, int j) { return g.y0 + Real(j - g.ng) * g.dy; }

// Inscribed polygon through every crossing of the circle with the grid lines, built
// independently of the cut-cell code: perimeter and area.
void inscribed_polygon(const gf::Grid& g, const gf::CircleWall& w, Real& perimeter, Real& area) {
  std::vector<std::pair<Real, std::pair<Real, Real>>> pts;
  auto add = [&](Real x, Real y) { pts.push_back({std::atan2(y - w.yc, x - w.xc), {x, y}}); };
  for (int i = 0; i <= g.ni(); ++i) {
    const Real x = face_x(g, i), d = x - w.xc;
    if (std::fabs(d) < w.R) {
      const Real s = std::sqrt(w.R * w.R - d * d);
      add(x, w.yc + s);
      add(x, w.yc - s);
    }
  }
  for (int j = 0; j <= g.nj(); ++j) {
    const Real y = face_y(g, j), d = y - w.yc;
    if (std::fabs(d) < w.R) {
      const Real s = std::sqrt(w.R * w.R - d * d);
      add(w.xc + s, y);
      add(w.xc - s, y);
    }
  }
  std::sort(pts.begin(), pts.end());
  perimeter = area = 0;
  for (size_t k = 0; k < pts.size(); ++k) {
    const auto& p = pts[k].second;
    const auto& q = pts[(k + 1) % pts.size()].second;
    perimeter += std::hypot(q.first - p.first, q.second - p.second);
    area += 0.5 * ((p.first - w.xc) * (q.second - w.yc) - (q.first - w.xc) * (p.second - w.yc));
  }
}

// Discrete divergence theorem on one cell for the fields (1, 0), (0, 1), (x, 0), (0, y),
// (x^2/2, 0), (0, y^2/2), in coordinates centred on the cell. With a straight wall these tie
// kappa, apertures, wall length, normal and both centroids together; returns the worst residual
// relative to the cell's scale.
Real divergence_residual(const gf::CutCellGeom& c, Real xlo, Real xhi, Real ylo, Real yhi) {
  const Real hx = xhi - xlo, hy = yhi - ylo, xm = 0.5 * (xlo + xhi), ym = 0.5 * (ylo + yhi);
  const Real a = c.kappa * hx * hy, L = c.wall_len;
  const Real wx = c.wcx - xm, wy = c.wcy - ym, vx = c.vcx - xm, vy = c.vcy - ym;
  const Real r0x = (c.ax_hi - c.ax_lo) * hy + L * c.wnx;
  const Real r0y = (c.ay_hi - c.ay_lo) * hx + L * c.wny;
  const Real r1x = a - (c.ax_hi + c.ax_lo) * hy * 0.5 * hx - L * c.wnx * wx;
  const Real r1y = a - (c.ay_hi + c.ay_lo) * hx * 0.5 * hy - L * c.wny * wy;
  // Along the wall x = wx - wny s, s in [-L/2, L/2]: mean of x^2 is wx^2 + wny^2 L^2 / 12.
  const Real r2x = a * vx - (c.ax_hi - c.ax_lo) * hy * hx * hx / 8 -
                   0.5 * L * c.wnx * (wx * wx + c.wny * c.wny * L * L / 12);
  const Real r2y = a * vy - (c.ay_hi - c.ay_lo) * hx * hy * hy / 8 -
                   0.5 * L * c.wny * (wy * wy + c.wnx * c.wnx * L * L / 12);
  const Real h = std::max(hx, hy);
  return std::max({std::fabs(r0x) / h, std::fabs(r0y) / h, std::fabs(r1x) / (h * h), std::fabs(r1y) / (h * h),
                   std::fabs(r2x) / (h * h * h), std::fabs(r2y) / (h * h * h)});
}

gf::CutCellGeom cell_of(const HostEB& h, int j, int i) {
  return {h.kappa(0, j, i), h.ax(0, j, i),  h.ax(0, j, i + 1), h.ay(0, j, i), h.ay(0, j + 1, i), h.wall_len(0, j, i),
          h.wnx(0, j, i),   h.wny(0, j, i), h.wcx(0, j, i),    h.wcy(0, j, i), h.vcx(0, j, i),   h.vcy(0, j, i)};
}

}  // namespace

// Fluid area and wall length converge at second order to pi R^2 and 2 pi R, and agree with the
// inscribed polygon through the grid-line crossings (built independently) to far better than that.
TEST(CutCellGeometry, AreaAndWallLengthConvergeSecondOrder) {
  const int ns[3] = {32, 64, 128};
  Real area_err[3], len_err[3];
  for (int r = 0; r < 3; ++r) {
    const gf::Grid g = unit_grid(ns[r]);
    const HostEB h = to_host(build_circle_geometry(g, kDrum));
    Real area = 0, len = 0;
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) {
        area += h.kappa(0, j, i) * g.dx * g.dy;
        len += h.wall_len(0, j, i);
      }
    Real poly_len, poly_area;
    inscribed_polygon(g, kDrum, poly_len, poly_area);
    area_err[r] = std::fabs(area - kPi * kDrum.R * kDrum.R);
    len_err[r] = std::fabs(len - 2 * kPi * kDrum.R);
    EXPECT_LT(area, kPi * kDrum.R * kDrum.R);  // inscribed: always short
    EXPECT_LT(len, 2 * kPi * kDrum.R);
    EXPECT_LT(std::fabs(area - poly_area), 0.05 * area_err[r]) << "n=" << ns[r];
    EXPECT_LT(std::fabs(len - poly_len), 0.05 * len_err[r]) << "n=" << ns[r];
    printf("n=%d  area err %.3e (vs polygon %.1e)  wall length err %.3e (vs polygon %.1e)\n", ns[r], area_err[r],
           std::fabs(area - poly_area), len_err[r], std::fabs(len - poly_len));
  }
  for (int r = 0; r < 2; ++r) {
    EXPECT_GT(std::log2(area_err[r] / area_err[r + 1]), 1.8);
    EXPECT_GT(std::log2(len_err[r] / len_err[r + 1]), 1.8);
  }
}

// Every cut cell satisfies the discrete divergence theorem for constant, linear and quadratic
// fields, the wall chord has both ends on the circle, and the normal is unit and outward.
TEST(CutCellGeometry, PerCellDivergenceTheoremAndExactChord) {
  const gf::Grid g = unit_grid(64);
  const HostEB h = to_host(build_circle_geometry(g, kDrum));
  int cut = 0;
  Real worst = 0, worst_chord = 0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const gf::CutCellGeom c = cell_of(h, j, i);
      const Real xlo = face_x(g, i), xhi = face_x(g, i + 1), ylo = face_y(g, j), yhi = face_y(g, j + 1);
      ASSERT_GE(c.kappa, 0);
      ASSERT_LE(c.kappa, 1);
      worst = std::max(worst, divergence_residual(c, xlo, xhi, ylo, yhi));
      if (c.wall_len == 0) continue;
      ++cut;
      EXPECT_NEAR(std::hypot(c.wnx, c.wny), 1, 1e-15);
      const Real rx = c.wcx - kDrum.xc, ry = c.wcy - kDrum.yc, rr = std::hypot(rx, ry);
      EXPECT_GT(c.wnx * rx + c.wny * ry, 0);
      // A chord's midpoint is at distance sqrt(R^2 - (L/2)^2) along its normal.
      worst_chord = std::max(worst_chord, std::fabs(rr * rr + 0.25 * c.wall_len * c.wall_len - kDrum.R * kDrum.R) /
                                              (kDrum.R * kDrum.R));
      worst_chord = std::max(worst_chord, std::fabs((c.wnx * rx + c.wny * ry) / rr - 1));
      EXPECT_GE(c.vcx, xlo);
      EXPECT_LE(c.vcx, xhi);
      EXPECT_GE(c.vcy, ylo);
      EXPECT_LE(c.vcy, yhi);
    }
  printf("%d cut cells, worst divergence residual %.2e, worst chord residual %.2e\n", cut, worst, worst_chord);
  EXPECT_GT(cut, 100);
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worst_chord, 1e-13);
}

// A face has one aperture: the per-cell geometry of both neighbours and the face arrays agree
// bitwise; full cells have all apertures 1, covered cells all 0.
TEST(CutCellGeometry, AperturesSharedBetweenNeighbours) {
  const gf::Grid g = unit_grid(48);
  const HostEB h = to_host(build_circle_geometry(g, kDrum));
  int full = 0, covered = 0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const gf::CutCellGeom c =
          gf::cut_cell_geometry(kDrum, face_x(g, i), face_x(g, i + 1), face_y(g, j), face_y(g, j + 1));
      ASSERT_EQ(c.ax_lo, h.ax(0, j, i));
      ASSERT_EQ(c.ax_hi, h.ax(0, j, i + 1));
      ASSERT_EQ(c.ay_lo, h.ay(0, j, i));
      ASSERT_EQ(c.ay_hi, h.ay(0, j + 1, i));
      ASSERT_EQ(c.kappa, h.kappa(0, j, i));
      if (i + 1 < g.ni()) {
        const gf::CutCellGeom e =
            gf::cut_cell_geometry(kDrum, face_x(g, i + 1), face_x(g, i + 2), face_y(g, j), face_y(g, j + 1));
        ASSERT_EQ(c.ax_hi, e.ax_lo);
      }
      if (j + 1 < g.nj()) {
        const gf::CutCellGeom n =
            gf::cut_cell_geometry(kDrum, face_x(g, i), face_x(g, i + 1), face_y(g, j + 1), face_y(g, j + 2));
        ASSERT_EQ(c.ay_hi, n.ay_lo);
      }
      const Real xm = g.xc(i), ym = g.yc(j);
      const Real far = std::hypot(xm - kDrum.xc, ym - kDrum.yc) - kDrum.R;
      if (far < -g.dx) {  // the whole cell is inside
        ++full;
        EXPECT_EQ(c.kappa, 1);
        EXPECT_EQ(c.ax_lo + c.ax_hi + c.ay_lo + c.ay_hi, 4);
        EXPECT_EQ(c.wall_len, 0);
      }
      if (far > g.dx) {
        ++covered;
        EXPECT_EQ(c.kappa, 0);
        EXPECT_EQ(c.ax_lo + c.ax_hi + c.ay_lo + c.ay_hi, 0);
      }
      if (c.kappa == 0) {
        EXPECT_EQ(c.ax_lo + c.ax_hi + c.ay_lo + c.ay_hi, 0);
      }
    }
  EXPECT_GT(full, 0);
  EXPECT_GT(covered, 0);
}

// Centre on a node and R = 5 h: corners (3, 4) h etc. lie exactly on the circle and the extreme
// points touch grid lines at nodes. No NaN, everything in range, the theorem still holds.
TEST(CutCellGeometry, GridAlignedCircleIsFinite) {
  gf::Grid g;
  g.nx = g.ny = 16;
  g.ng = 2;
  g.x0 = g.y0 = 0;
  g.dx = g.dy = 1.0 / 16;
  const gf::CircleWall w{0.5, 0.5, 5.0 / 16};
  ASSERT_EQ(gf::circle_level_set(w, 0.5 + 3.0 / 16, 0.5 + 4.0 / 16), 0.0);  // really on the circle
  const HostEB h = to_host(build_circle_geometry(g, w));
  Real area = 0, worst = 0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const gf::CutCellGeom c = cell_of(h, j, i);
      const Real v[] = {c.kappa, c.ax_lo, c.ax_hi, c.ay_lo, c.ay_hi, c.wall_len, c.wnx, c.wny, c.wcx, c.wcy, c.vcx, c.vcy};
      for (Real x : v) ASSERT_TRUE(std::isfinite(x)) << "cell " << i << "," << j;
      for (Real a : {c.kappa, c.ax_lo, c.ax_hi, c.ay_lo, c.ay_hi}) {
        ASSERT_GE(a, 0);
        ASSERT_LE(a, 1);
      }
      if (c.wall_len > 0) {
        EXPECT_NEAR(std::hypot(c.wnx, c.wny), 1, 1e-15);
      }
      worst = std::max(worst, divergence_residual(c, face_x(g, i), face_x(g, i + 1), face_y(g, j), face_y(g, j + 1)));
      area += c.kappa * g.dx * g.dy;
    }
  Real poly_len, poly_area;
  inscribed_polygon(g, w, poly_len, poly_area);
  EXPECT_NEAR(area, poly_area, 1e-14);  // crossings at nodes are shared, so the polygons coincide
  EXPECT_LT(worst, 1e-13);
}

// The 16x16 tumbler's drum (R = 5 h, origin -8 h: not binary fractions) has vertices on the circle
// at the (3, 4, 5) points, where round-off put the level set a few ulps below zero: cells of kappa
// 5e-31 with apertures of 1e-15 (noise) appeared, and the run lost mass at 3e-7 within 0.01 s.
// A corner within 1e-13 R of the circle is wall: no cell is cut by less than round-off.
TEST(CutCellGeometry, VerticesOnTheCircleByRoundOffGiveNoSlivers) {
  for (int n : {16, 32}) {  // 10 and 26 cells across: R = 5 h (3, 4, 5) and 13 h (5, 12, 13)
    gf::Grid g;
    g.nx = g.ny = n;
    g.ng = 2;
    const Real R = 0.05, L = 2 * R * n / (n - 6);
    g.dx = g.dy = L / n;
    g.x0 = g.y0 = -L / 2;
    const gf::CircleWall w{0, 0, R};
    const HostEB h = to_host(build_circle_geometry(g, w));
    Real smallest = 1, area = 0;
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) {
        const gf::CutCellGeom c = cell_of(h, j, i);
        if (c.kappa > 0) smallest = std::min(smallest, c.kappa);
        for (Real a : {c.ax_lo, c.ax_hi, c.ay_lo, c.ay_hi}) {
          if (a > 0) {
            EXPECT_GT(a, 1e-6) << "n " << n << " cell " << i << "," << j;
          }
        }
        area += c.kappa * g.dx * g.dy;
      }
    std::printf("  %dx%d drum: smallest cut cell kappa %.3g\n", n, n, smallest);
    EXPECT_GT(smallest, 1e-6) << n;
    Real poly_len, poly_area;
    inscribed_polygon(g, w, poly_len, poly_area);
    EXPECT_NEAR(area, poly_area, 1e-13 * poly_area) << n;
  }
}

// Near tangency the circle dips through a single edge (both its corners outside). That edge is
// closed on both sides: the cell above is covered, the one below cut by a chord of its side edges.
TEST(CutCellGeometry, DipThroughOneEdgeIsClosedConsistently) {
  const Real h = 0.01;
  const gf::CircleWall w{0.5 * h, -1.0, 1.0 + 1e-3 * h};  // top point 0.001 h above y = 0
  const gf::CutCellGeom above = gf::cut_cell_geometry(w, 0, h, 0, h);
  const gf::CutCellGeom below = gf::cut_cell_geometry(w, 0, h, -h, 0);
  EXPECT_LT(gf::circle_level_set(w, 0.5 * h, 0), 0);  // the edge midpoint is fluid
  EXPECT_EQ(above.kappa, 0);
  EXPECT_EQ(above.ay_lo, 0);
  EXPECT_EQ(below.ay_hi, 0);
  EXPECT_GT(below.kappa, 0.99);
  EXPECT_NEAR(below.wny, 1, 1e-6);
  EXPECT_LT(divergence_residual(below, 0, h, -h, 0), 1e-13);
}

// A corner barely inside gives a tiny cell (kappa ~ 1e-20) with finite, in-cell moments.
TEST(CutCellGeometry, TinyCellIsWellDefined) {
  const Real h = 0.01;
  const gf::CircleWall w{-1.0, -1.0, std::sqrt(2.0) + 1e-10 * h};  // corner (0, 0) inside by 1e-10 h
  const gf::CutCellGeom c = gf::cut_cell_geometry(w, 0, h, 0, h);
  // Crossings at s = sqrt(R^2 - 1) - 1 ~ 1.41e-10 h from the corner on both edges.
  const Real sx = std::sqrt(w.R * w.R - 1) - 1;
  EXPECT_NEAR(c.kappa, 0.5 * sx * sx / (h * h), 1e-3 * c.kappa);
  EXPECT_GT(c.kappa, 0);
  EXPECT_NEAR(c.wall_len, std::sqrt(2.0) * sx, 1e-3 * c.wall_len);
  EXPECT_NEAR(c.wnx, std::sqrt(0.5), 1e-3);
  EXPECT_NEAR(c.wny, std::sqrt(0.5), 1e-3);
  EXPECT_NEAR(c.vcx, sx / 3, 1e-3 * sx);
  EXPECT_NEAR(c.vcy, sx / 3, 1e-3 * sx);
  EXPECT_NEAR(c.wcx, sx / 2, 1e-3 * sx);
  EXPECT_NEAR(c.wcy, sx / 2, 1e-3 * sx);
  EXPECT_LT(divergence_residual(c, 0, h, 0, h), 1e-13);
}

// ---------------------------------------------------------------------------------------------
// State redistribution

namespace {

struct SrdCase {
  gf::Grid g = unit_grid(64);
  gf::EBGeometry eb = build_circle_geometry(g, kDrum);
  gf::StateRedistribution srd{g, eb};
  gf::Array3::HostMirror kappa = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), eb.kappa);
  gf::IArray3::HostMirror mask =
      Kokkos::create_mirror_view_and_copy(gf::HostSpace(), srd.neighbourhood_masks());
};

gf::Array4 random_state(const gf::Grid& g, int nvar, unsigned seed, gf::Array4::HostMirror& host) {
  gf::Array4 U("U", nvar, g.nk(), g.nj(), g.ni());
  host = Kokkos::create_mirror(U);  // a real copy even when U is host memory
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> uni(0, 1);
  for (int n = 0; n < nvar; ++n)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) host(n, 0, j, i) = (n + 1) * (uni(rng) - 0.3 * n);
  Kokkos::deep_copy(U, host);
  return U;
}

}  // namespace

// sum(kappa U) over the interior is unchanged to round-off on random data.
TEST(StateRedistribution, ConservesOnRandomData) {
  SrdCase c;
  const int nvar = 3;
  gf::Array4::HostMirror before;
  gf::Array4 U = random_state(c.g, nvar, 12345u, before);
  c.srd.apply(U, nvar);
  auto after = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), U);
  const gf::Box in = c.g.interior();
  for (int n = 0; n < nvar; ++n) {
    Real s0 = 0, s1 = 0, sabs = 0;
    for (int j = in.jl; j < in.ju; ++j)
      for (int i = in.il; i < in.iu; ++i) {
        s0 += c.kappa(0, j, i) * before(n, 0, j, i);
        s1 += c.kappa(0, j, i) * after(n, 0, j, i);
        sabs += c.kappa(0, j, i) * std::fabs(before(n, 0, j, i));
      }
    printf("var %d: relative change of sum(kappa U) %.2e\n", n, std::fabs(s1 - s0) / sabs);
    EXPECT_LT(std::fabs(s1 - s0), 1e-14 * sabs);
  }
}

// Output lies within the global range of the input and, cell by cell, within the range over the
// union of the neighbourhoods containing it; cells away from the wall, covered cells and ghosts
// are untouched; small cells do change.
TEST(StateRedistribution, BoundedAndLocal) {
  SrdCase c;
  const int nvar = 2;
  gf::Array4::HostMirror before;
  gf::Array4 U = random_state(c.g, nvar, 777u, before);
  c.srd.apply(U, nvar);
  auto after = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), U);
  const gf::Box in = c.g.interior();
  auto interior = [&](int j, int i) { return j >= in.jl && j < in.ju && i >= in.il && i < in.iu; };
  int changed_small = 0, small = 0, untouched_far = 0;
  for (int n = 0; n < nvar; ++n) {
    Real gmin = 1e300, gmax = -1e300;
    for (int j = in.jl; j < in.ju; ++j)
      for (int i = in.il; i < in.iu; ++i)
        if (c.kappa(0, j, i) > 0) {
          gmin = std::min(gmin, before(n, 0, j, i));
          gmax = std::max(gmax, before(n, 0, j, i));
        }
    const Real tol = 1e-14 * (gmax - gmin);
    for (int j = 0; j < c.g.nj(); ++j)
      for (int i = 0; i < c.g.ni(); ++i) {
        const Real u = after(n, 0, j, i);
        if (!interior(j, i) || c.kappa(0, j, i) == 0) {
          ASSERT_EQ(u, before(n, 0, j, i));
          continue;
        }
        EXPECT_GE(u, gmin - tol);
        EXPECT_LE(u, gmax + tol);
        // Range over every neighbourhood that holds (j, i).
        Real lmin = 1e300, lmax = -1e300;
        bool all_full = true;
        for (int oj = -2; oj <= 2; ++oj)
          for (int oi = -2; oi <= 2; ++oi) all_full = all_full && c.kappa(0, j + oj, i + oi) == 1;
        for (int oj = -1; oj <= 1; ++oj)
          for (int oi = -1; oi <= 1; ++oi) {
            const int cj = j + oj, ci = i + oi;
            if (!interior(cj, ci) || !(c.mask(0, cj, ci) & gf::srd_bit(-oi, -oj))) continue;
            for (int mj = -1; mj <= 1; ++mj)
              for (int mi = -1; mi <= 1; ++mi)
                if (c.mask(0, cj, ci) & gf::srd_bit(mi, mj)) {
                  lmin = std::min(lmin, before(n, 0, cj + mj, ci + mi));
                  lmax = std::max(lmax, before(n, 0, cj + mj, ci + mi));
                }
          }
        EXPECT_GE(u, lmin - tol) << i << "," << j;
        EXPECT_LE(u, lmax + tol) << i << "," << j;
        if (all_full) {
          ++untouched_far;
          EXPECT_EQ(u, before(n, 0, j, i));
        }
        if (c.kappa(0, j, i) < 0.5) {
          ++small;
          changed_small += u != before(n, 0, j, i);
        }
      }
  }
  EXPECT_GT(untouched_far, 1000);
  EXPECT_GT(small, 50);
  EXPECT_EQ(changed_small, small);
}

// A constant state (one value per component) is reproduced bit for bit.
TEST(StateRedistribution, ConstantStateUnchangedExactly) {
  SrdCase c;
  const int nvar = 3;
  gf::Array4 U("U", nvar, c.g.nk(), c.g.nj(), c.g.ni());
  const Real values[nvar] = {1.0 / 3.0, -7.123456789e5, 2.718281828e-9};
  auto host = Kokkos::create_mirror_view(U);
  for (int n = 0; n < nvar; ++n) Kokkos::deep_copy(Kokkos::subview(host, n, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL), values[n]);
  Kokkos::deep_copy(U, host);
  c.srd.apply(U, nvar);
  auto after = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), U);
  int bad = 0;
  for (int n = 0; n < nvar; ++n)
    for (int j = 0; j < c.g.nj(); ++j)
      for (int i = 0; i < c.g.ni(); ++i) bad += after(n, 0, j, i) != values[n];
  EXPECT_EQ(bad, 0);
}

// Every small cell merges into a neighbourhood of volume >= 1/2 made of adjacent fluid cells;
// other fluid cells are their own neighbourhood. A unit of mass dropped into a small cell ends
// up spread over at least a quarter cell's worth of volume (no 1/kappa blow-up).
TEST(StateRedistribution, SmallCellsReachHalfACell) {
  SrdCase c;
  const gf::Box in = c.g.interior();
  auto nrs = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), c.srd.overlap_counts());
  auto vhat = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), c.srd.weighted_volumes());
  int small = 0;
  Real min_vol = 1, min_vhat = 1, max_n = 0, min_kappa = 1;
  std::vector<std::pair<int, int>> small_cells;
  for (int j = in.jl; j < in.ju; ++j)
    for (int i = in.il; i < in.iu; ++i) {
      const Real k = c.kappa(0, j, i);
      const int m = c.mask(0, j, i);
      if (k == 0) {
        EXPECT_EQ(m, 0);
        continue;
      }
      EXPECT_TRUE(m & gf::srd_bit(0, 0));
      max_n = std::max(max_n, nrs(0, j, i));
      if (k >= 0.5) {
        EXPECT_EQ(m, gf::srd_bit(0, 0));
        continue;
      }
      ++small;
      min_kappa = std::min(min_kappa, k);
      small_cells.push_back({j, i});
      Real vol = 0;
      for (int oj = -1; oj <= 1; ++oj)
        for (int oi = -1; oi <= 1; ++oi)
          if (m & gf::srd_bit(oi, oj)) {
            EXPECT_GT(c.kappa(0, j + oj, i + oi), 0);
            vol += c.kappa(0, j + oj, i + oi);
          }
      EXPECT_GE(vol, 0.5);
      min_vol = std::min(min_vol, vol);
      min_vhat = std::min(min_vhat, vhat(0, j, i));
    }
  EXPECT_GT(small, 50);

  // Mass m in one small cell s: U_s = m / kappa_s, zero elsewhere.
  Real worst_amplification = 0;
  gf::Array4 U("U", 1, c.g.nk(), c.g.nj(), c.g.ni());
  auto host = Kokkos::create_mirror_view(U);
  for (size_t s = 0; s < small_cells.size(); ++s) {
    const int j = small_cells[s].first, i = small_cells[s].second;
    Kokkos::deep_copy(host, 0.0);
    host(0, 0, j, i) = 1.0 / c.kappa(0, j, i);
    Kokkos::deep_copy(U, host);
    c.srd.apply(U, 1);
    Kokkos::deep_copy(host, U);
    for (int jj = j - 2; jj <= j + 2; ++jj)
      for (int ii = i - 2; ii <= i + 2; ++ii) worst_amplification = std::max(worst_amplification, host(0, 0, jj, ii));
  }
  printf("%d small cells (kappa >= %.2e): min merged volume %.3f, min weighted volume %.3f, max overlap %g, "
         "worst value per unit mass %.3f\n",
         small, min_kappa, min_vol, min_vhat, max_n, worst_amplification);
  // Q_i = m / (N_s Vhat_i) and U_j averages such Q_i: at most 1 / min(Vhat), instead of 1 / kappa_s.
  EXPECT_LE(worst_amplification, (1 + 1e-12) / min_vhat);
  EXPECT_LT(worst_amplification, 8.0);
  EXPECT_LT(worst_amplification, 0.05 / min_kappa);
}

// In 3D (a cylinder along z) every k plane is redistributed on its own and still conserved.
TEST(StateRedistribution, ConservesPerPlaneIn3D) {
  gf::Grid g = unit_grid(32);
  g.nz = 2;
  g.dz = g.dx;
  const gf::EBGeometry eb = build_circle_geometry(g, kDrum);
  const gf::StateRedistribution srd(g, eb);
  auto kappa = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), eb.kappa);
  gf::Array4 U("U", 1, g.nk(), g.nj(), g.ni());
  auto before = Kokkos::create_mirror(U);
  std::mt19937 rng(99u);
  std::uniform_real_distribution<Real> uni(0, 1);
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) before(0, k, j, i) = uni(rng);
  Kokkos::deep_copy(U, before);
  srd.apply(U, 1);
  auto after = Kokkos::create_mirror_view_and_copy(gf::HostSpace(), U);
  const gf::Box in = g.interior();
  int changed = 0;
  for (int k = 0; k < g.nk(); ++k) {
    Real s0 = 0, s1 = 0;
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) {
        const bool interior = k >= in.kl && k < in.ku && j >= in.jl && j < in.ju && i >= in.il && i < in.iu;
        if (!interior) {
          ASSERT_EQ(after(0, k, j, i), before(0, k, j, i));
          continue;
        }
        s0 += kappa(k, j, i) * before(0, k, j, i);
        s1 += kappa(k, j, i) * after(0, k, j, i);
        changed += after(0, k, j, i) != before(0, k, j, i);
      }
    if (k >= in.kl && k < in.ku) {
      EXPECT_LT(std::fabs(s1 - s0), 1e-14 * s0);
    }
  }
  EXPECT_GT(changed, 0);
}
