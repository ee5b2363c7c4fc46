#pragma once
// Test-side construction of diffusion problems for the implicit solvers, and an independent host
// reference of the operator (assembled face by face, not through the device stencil).
#include <cmath>
#include <functional>
#include <random>

#include "solvers/cell_operator.hpp"

namespace mg_test {

using gf::Real;
using Host3 = gf::Array3::HostMirror;
using PointFn = std::function<Real(Real, Real)>;

// -div(eta grad u) + m u = f with u = wall(x, y) on non-periodic boundaries and on the faces of
// covered cells (a staircase wall at the face centre). Cell-centred, harmonic face conductances.
struct DiffusionSpec {
  PointFn eta = [](Real, Real) { return Real(1); };
  PointFn mass = [](Real, Real) { return Real(0); };
  PointFn source = [](Real, Real) { return Real(0); };
  PointFn wall = [](Real, Real) { return Real(0); };
  std::function<bool(Real, Real)> covered = [](Real, Real) { return false; };
};

struct Problem {
  gf::CellOperator op;
  gf::Array3 b;
};

inline gf::Grid unit_square(int n, int ng = 2) {
  gf::Grid g;
  g.nx = g.ny = n;
  g.ng = ng;
  g.dx = g.dy = Real(1) / n;
  return g;
}

inline Problem build_problem(const gf::Grid& g, bool px, bool py, const DiffusionSpec& s) {
  Problem p{gf::CellOperator::zeros(g, px, py), gf::Array3("test_b", g.nk(), g.nj(), g.ni())};
  auto a = Kokkos::create_mirror_view(p.op.a);
  auto wx = Kokkos::create_mirror_view(p.op.wx);
  auto wy = Kokkos::create_mirror_view(p.op.wy);
  auto b = Kokkos::create_mirror_view(p.b);
  p.op.a_wall = gf::Array3("test_a_wall", g.nk(), g.nj(), g.ni());
  auto aw = Kokkos::create_mirror_view(p.op.a_wall);
  Kokkos::deep_copy(aw, 0.0);
  Kokkos::deep_copy(a, 0.0);
  Kokkos::deep_copy(wx, 0.0);
  Kokkos::deep_copy(wy, 0.0);
  Kokkos::deep_copy(b, 0.0);
  const gf::Box in = g.interior();
  const Real vol = g.dx * g.dy;
  auto cov = [&](int j, int i) { return s.covered(g.xc(i), g.yc(j)); };
  auto harmonic = [](Real e1, Real e2) { return e1 + e2 > 0 ? 2 * e1 * e2 / (e1 + e2) : Real(0); };
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il; i < in.iu; ++i) {
      if (cov(j, i)) {
        a(0, j, i) = 1;
        continue;
      }
      a(0, j, i) += s.mass(g.xc(i), g.yc(j)) * vol;
      b(0, j, i) += s.source(g.xc(i), g.yc(j)) * vol;
    }
  }
  // Adds the coupling of cells (j1, i1) and (j2, i2) across a face at (xf, yf), or a Dirichlet wall
  // to whichever of them is not covered. Wall conductance: eta * area / (h / 2).
  auto face = [&](int j1, int i1, int j2, int i2, Real xf, Real yf, Real area, Real h, Real& w) {
    const bool c1 = cov(j1, i1), c2 = cov(j2, i2);
    if (c1 && c2) return;
    if (!c1 && !c2) {
      w = harmonic(s.eta(g.xc(i1), g.yc(j1)), s.eta(g.xc(i2), g.yc(j2))) * area / h;
      return;
    }
    const int j = c1 ? j2 : j1, i = c1 ? i2 : i1;
    const Real ww = s.eta(g.xc(i), g.yc(j)) * area / (h / 2);
    a(0, j, i) += ww;
    aw(0, j, i) += ww;
    b(0, j, i) += ww * s.wall(xf, yf);
  };
  auto boundary_wall = [&](int j, int i, Real xf, Real yf, Real area, Real h) {
    if (cov(j, i)) return;
    const Real ww = s.eta(g.xc(i), g.yc(j)) * area / (h / 2);
    a(0, j, i) += ww;
    aw(0, j, i) += ww;
    b(0, j, i) += ww * s.wall(xf, yf);
  };
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il + 1; i < in.iu; ++i) face(j, i - 1, j, i, g.xc(i) - g.dx / 2, g.yc(j), g.dy, g.dx, wx(0, j, i));
    if (px) {
      face(j, in.iu - 1, j, in.il, g.x0, g.yc(j), g.dy, g.dx, wx(0, j, in.il));
      wx(0, j, in.iu) = wx(0, j, in.il);
    } else {
      boundary_wall(j, in.il, g.x0, g.yc(j), g.dy, g.dx);
      boundary_wall(j, in.iu - 1, g.x0 + g.nx * g.dx, g.yc(j), g.dy, g.dx);
    }
  }
  for (int i = in.il; i < in.iu; ++i) {
    for (int j = in.jl + 1; j < in.ju; ++j) face(j - 1, i, j, i, g.xc(i), g.yc(j) - g.dy / 2, g.dx, g.dy, wy(0, j, i));
    if (py) {
      face(in.ju - 1, i, in.jl, i, g.xc(i), g.y0, g.dx, g.dy, wy(0, in.jl, i));
      wy(0, in.ju, i) = wy(0, in.jl, i);
    } else {
      boundary_wall(in.jl, i, g.xc(i), g.y0, g.dx, g.dy);
      boundary_wall(in.ju - 1, i, g.xc(i), g.y0 + g.ny * g.dy, g.dx, g.dy);
    }
  }
  Kokkos::deep_copy(p.op.a, a);
  Kokkos::deep_copy(p.op.wx, wx);
  Kokkos::deep_copy(p.op.wy, wy);
  Kokkos::deep_copy(p.op.a_wall, aw);
  Kokkos::deep_copy(p.b, b);
  return p;
}

// y = A x on the host, accumulated face by face: each coupling w (x_L - x_R) goes to both cells.
// absolute: y = |A| |x| instead (the scale of the round-off in evaluating A x).
inline Host3 host_apply(const gf::CellOperator& op, const Host3& x, bool absolute = false) {
  auto a = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), op.a);
  auto wx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), op.wx);
  auto wy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), op.wy);
  Host3 y("host_y", x.extent(0), x.extent(1), x.extent(2));
  const gf::Box in = op.grid.interior();
  for (int j = in.jl; j < in.ju; ++j)
    for (int i = in.il; i < in.iu; ++i) y(0, j, i) = a(0, j, i) * (absolute ? std::fabs(x(0, j, i)) : x(0, j, i));
  auto couple = [&](int j1, int i1, int j2, int i2, Real w) {
    if (absolute) {
      const Real both = w * (std::fabs(x(0, j1, i1)) + std::fabs(x(0, j2, i2)));
      y(0, j1, i1) += both;
      y(0, j2, i2) += both;
      return;
    }
    const Real flux = w * (x(0, j1, i1) - x(0, j2, i2));
    y(0, j1, i1) += flux;
    y(0, j2, i2) -= flux;
  };
  for (int j = in.jl; j < in.ju; ++j) {
    for (int i = in.il + 1; i < in.iu; ++i) couple(j, i - 1, j, i, wx(0, j, i));
    if (op.periodic_x) couple(j, in.iu - 1, j, in.il, wx(0, j, in.il));
  }
  for (int i = in.il; i < in.iu; ++i) {
    for (int j = in.jl + 1; j < in.ju; ++j) couple(j - 1, i, j, i, wy(0, j, i));
    if (op.periodic_y) couple(in.ju - 1, i, in.jl, i, wy(0, in.jl, i));
  }
  return y;
}

inline Real host_dot(const gf::Grid& g, const Host3& x, const Host3& y) {
  const gf::Box in = g.interior();
  Real s = 0;
  for (int j = in.jl; j < in.ju; ++j)
    for (int i = in.il; i < in.iu; ++i) s += x(0, j, i) * y(0, j, i);
  return s;
}

// Uniform random values in [lo, hi) on the interior, `ghost` elsewhere.
inline gf::Array3 random_field(const gf::Grid& g, std::mt19937& rng, Real lo, Real hi, Real ghost = 0) {
  gf::Array3 f("test_random", g.nk(), g.nj(), g.ni());
  auto h = Kokkos::create_mirror_view(f);
  Kokkos::deep_copy(h, ghost);
  std::uniform_real_distribution<Real> u(lo, hi);
  const gf::Box in = g.interior();
  for (int j = in.jl; j < in.ju; ++j)
    for (int i = in.il; i < in.iu; ++i) h(0, j, i) = u(rng);
  Kokkos::deep_copy(f, h);
  return f;
}

inline Host3 to_host(const gf::Array3& v) { return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v); }

}  // namespace mg_test
