// Flow scenes: the verification cases of MODEL.md section 5 on the flow solver. Each is a case.scene
// name with its own initial state and exact solution; all share the flow keys declared here.
#include <cmath>
#include <string>

#include "physics/flow/flow_scene.hpp"
#include "scenes/flow_common.hpp"
#include "scenes/scene_builders.hpp"
#include "verify/exact_solutions.hpp"

namespace gf {

namespace {

// Initial states as per-cell rules (x, y) -> (Phi, ux, uy, T, c). Named functors, not lambdas:
// CUDA allows no device lambda inside the generic lambdas handed to build_flow (docs/portability.md).
struct UniformRule {
  Real Phi, ux, T, c;
  KOKKOS_INLINE_FUNCTION void operator()(Real, Real, Real* w) const {
    w[0] = Phi; w[1] = ux; w[2] = 0; w[3] = T; w[4] = c;
  }
};

// Rows of Phi from the bottom (rows(j), 0 above the bed), uniform T where Phi > 0.
struct RowsRule {
  Kokkos::View<const Real*, MemSpace> rows;
  Real y0, dy, T, c;
  KOKKOS_INLINE_FUNCTION void operator()(Real, Real y, Real* w) const {
    const int j = int((y - y0) / dy);
    w[0] = rows(j); w[1] = 0; w[2] = 0; w[3] = w[0] > 0 ? T : Real(0); w[4] = c;
  }
};

// Simple shear: u_x linear from ulo at y0 to uhi at y0 + H.
struct ShearRule {
  Real Phi, T, c, ulo, uhi, y0, H;
  KOKKOS_INLINE_FUNCTION void operator()(Real, Real y, Real* w) const {
    w[0] = Phi; w[1] = ulo + (uhi - ulo) * (y - y0) / H; w[2] = 0; w[3] = T; w[4] = c;
  }
};

// A block x < xw, y < yh of (Phi, T), vacuum elsewhere.
struct BlockRule {
  Real Phi, T, c, xw, yh;
  KOKKOS_INLINE_FUNCTION void operator()(Real x, Real y, Real* w) const {
    const bool in = x < xw && y < yh;
    w[0] = in ? Phi : Real(0); w[1] = 0; w[2] = 0; w[3] = in ? T : Real(0); w[4] = c;
  }
};

// Cell average of cos(k (x - shift)) over [xl, xl + dx].
KOKKOS_INLINE_FUNCTION Real cell_average_cos(Real k, Real dx, Real xl, Real shift) {
  return (kmath::sin(k * (xl + dx - shift)) - kmath::sin(k * (xl - shift))) / (k * dx);
}

// The acoustic wave's cell averages at t = 0.
struct AcousticRule {
  Real Pa, a, cs, T, k, dx, x0;
  KOKKOS_INLINE_FUNCTION void operator()(Real x, Real, Real* w) const {
    const Real cw = cell_average_cos(k, dx, x - Real(0.5) * dx, x0);
    w[0] = Pa * (1 + a * cw); w[1] = cs * a * cw; w[2] = 0; w[3] = T; w[4] = 0;
  }
};

// Homogeneous cooling (MODEL 5.1 / 5.2): uniform state at rest, no gravity.
template <bool kYield>
std::unique_ptr<Scene> build_cooling(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Real Phi = pp.real("initial.Phi"), T = pp.real("initial.T"), c = pp.real("initial.c");
    const Material mat = s.setup().material;
    if (kYield != (Phi > mat.Phi0))
      pp.fail("initial.Phi", kYield ? "haff-yield needs Phi above material.Phi0" : "haff needs Phi at most material.Phi0");
    if (!(T > 0)) pp.fail("initial.T", "homogeneous cooling needs T > 0");
    if (!(Phi < phimax(s.setup().segregation ? c : Real(0), mat.packing))) pp.fail("initial.Phi", "must be below Phimax(c)");
    s.set_primitives(primitives_from(s.state().grid, UniformRule{Phi, 0, T, c}));
    using S = std::decay_t<decltype(s)>;
    s.set_exact_error([Phi, T, c, mat](const S& sc) {
      const Real G = compress_G(Phi, phimax(sc.setup().segregation ? c : Real(0), mat.packing));
      const Real t = sc.state().time;
      const Real Te = kYield ? verify::yield_cooling_temperature(t, T, G, p_yield(Phi, G, mat), Phi, mat)
                             : verify::haff_temperature(t, T, G, mat);
      return primitive_error(sc, flow::wT, [Te](Real, Real) { return Te; }, T);
    });
  });
}

// Exact lithostatic column at rest (MODEL.md section 2) holding mass M per unit width on the
// bottom wall: Phi(depth) from p(depth); the surface height h_s solves int_0^h_s Phi = M.
struct LithostaticProfile {
  Material mat;
  Real Pm, gabs, h_s = 0;
  // Phi0 at the surface itself (depth 0): Simpson's first node is there, and 0 in its place would
  // lose Phi0 h / 1200 of the mass, raise h_s and put an error that grows as dy shrinks into the
  // reference's surface cell.
  Real Phi_at_depth(Real depth) const {
    return depth < 0 ? Real(0) : lithostatic_Phi(lithostatic_p_at_depth(depth, Pm, mat, gabs), Pm, mat);
  }
  Real mass_below_surface(Real h) const {  // int_0^h Phi(depth) d depth, Simpson on 400 panels
    const int n = 400;
    Real sum = 0;
    for (int m = 0; m <= n; ++m) sum += (m == 0 || m == n ? 1 : (m % 2 ? 4 : 2)) * Phi_at_depth(h * m / n);
    return sum * h / (3 * n);
  }
  LithostaticProfile(Material m, Real pm, Real g, Real M) : mat(m), Pm(pm), gabs(g) {
    Real lo = 0, hi = M / m.Phi0;  // Phi >= Phi0 in the bed, so h_s <= M / Phi0
    for (int it = 0; it < 100; ++it) {
      const Real mid = Real(0.5) * (lo + hi);
      (mass_below_surface(mid) < M ? lo : hi) = mid;
    }
    h_s = Real(0.5) * (lo + hi);
  }
  // Average of Phi over the cell [y0, y1] (Gauss-Legendre, 8 points; the surface is split out).
  Real cell_average(Real y0, Real y1) const {
    const Real a = y0, b = std::min(y1, h_s);
    if (b <= a) return 0;
    static const Real x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const Real w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    Real sum = 0;
    for (int q = 0; q < 4; ++q)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        const Real y = Real(0.5) * (a + b) + sgn * x[q] * Real(0.5) * (b - a);
        sum += w[q] * Phi_at_depth(h_s - y);
      }
    return sum * Real(0.5) * (b - a) / (y1 - y0);
  }
};

// Rows of the discrete equilibrium the well-balanced scheme keeps at rest: p_j - p_{j+1} =
// |g| dy (Phi_j + Phi_{j+1}) / 2 with Phi = lithostatic_Phi(p), from the top row, whose upper face
// (the free surface) carries nothing: its centre holds half its own weight, p = |g| dy Phi / 2.
// Both pressure steps rest there (the implicit step's free-surface face, kernels/allspeed.hpp).
std::vector<Real> discrete_lithostatic_rows(int top_row, Real dy, Real Pm, Real gabs, const Material& mat) {
  std::vector<Real> Phi(top_row + 1), p(top_row + 1);
  const int first = top_row;
  for (int j = first; j >= 0; --j) {
    // Above the top row: nothing (p = Phi = 0), which leaves the top row its half weight.
    const Real p_above = j < top_row ? p[j + 1] : Real(0), Phi_above = j < top_row ? Phi[j + 1] : Real(0);
    Real pj = p_above + gabs * dy * Phi_above;
    for (int it = 0; it < 200; ++it) {  // contraction: |dPhi/dp| |g| dy / 2 << 1
      const Real next = p_above + gabs * dy * Real(0.5) * (Phi_above + lithostatic_Phi(pj, Pm, mat));
      if (next == pj) break;
      pj = next;
    }
    p[j] = pj;
    Phi[j] = lithostatic_Phi(pj, Pm, mat);
  }
  return Phi;
}

// kCoupled: the coupled segregating column, segregation-packing (no exact solution: c changes the packing under way).
template <bool kCoupled>
std::unique_ptr<Scene> build_column(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const FlowSetup& f = s.setup();
    const Grid g = s.state().grid;
    if (f.gravity[0] != 0 || !(f.gravity[1] < 0)) pp.fail("flow.gravity", "the lithostatic column needs gravity along -y");
    if (f.bc.lo[1] != BoundaryKind::Wall) pp.fail("boundary.y", "the lithostatic column needs a bottom wall");
    const Real c = pp.real("initial.c");
    const Material mat = f.material;
    const Real Pm = phimax(f.segregation ? c : Real(0), mat.packing);
    const Real gabs = -f.gravity[1];
    const int top = std::max(0, int(std::lround(pp.real("initial.bed_height") * g.ny)) - 1);
    const Real H = (top + 1) * g.dy;
    Kokkos::View<Real*, HostSpace> rows_h("lithostatic_rows", g.ny);
    if (pp.str("initial.state") == "equilibrium") {
      const auto rows = discrete_lithostatic_rows(top, g.dy, Pm, gabs, mat);
      for (int j = 0; j <= top; ++j) rows_h(j) = rows[j];
    } else {
      const Real Phi = pp.real("initial.Phi");
      if (!(Phi > 0) || Phi >= Pm) pp.fail("initial.Phi", "the uniform bed needs 0 < Phi < Phimax");
      for (int j = 0; j <= top; ++j) rows_h(j) = Phi;
    }
    auto rows = Kokkos::create_mirror_view_and_copy(MemSpace(), rows_h);
    const Real T = pp.real("initial.T"), y0 = g.y0, dy = g.dy;
    s.set_primitives(primitives_from(g, RowsRule{rows, y0, dy, T, c}));
    Real M = 0;
    for (int j = 0; j < g.ny; ++j) M += rows_h(j) * dy;
    (void)H;
    if constexpr (kCoupled) {
      if (!f.segregation) pp.fail("segregation.enabled", "the segregating column needs segregation on");
      return;
    }
    const LithostaticProfile exact(mat, Pm, gabs, M);
    using S = std::decay_t<decltype(s)>;
    s.set_exact_error([exact, y0, dy](const S& sc) {
      return primitive_error(sc, flow::wPhi, [&](Real, Real y) {
        const Real yl = y - Real(0.5) * dy;
        return exact.cell_average(yl - y0, yl - y0 + dy);
      }, exact.mat.Phi0);
    });
  });
}

// Simple shear between the y walls (MODEL 5.4): uniform Phi, linear velocity, no gravity. Steady
// state: uniform T = 3 eta0 gamma^2 / (2 eps0) and shear stress / pressure = sqrt(2 eta0 eps0 / 3).
std::unique_ptr<Scene> build_shear(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const FlowSetup& f = s.setup();
    const Grid g = s.state().grid;
    if (f.bc.lo[1] != BoundaryKind::Wall) pp.fail("boundary.y", "simple shear needs walls in y");
    if (f.gravity[0] != 0 || f.gravity[1] != 0) pp.fail("flow.gravity", "simple shear runs without gravity");
    const Real Phi = pp.real("initial.Phi"), T = pp.real("initial.T"), c = pp.real("initial.c");
    const Real ulo = f.wall_velocity[1][0], uhi = f.wall_velocity[1][1], y0 = g.y0, H = g.ny * g.dy;
    if (ulo == uhi) pp.fail("boundary.wall_velocity_yhi", "simple shear needs different wall velocities");
    if (!(Phi < phimax(f.segregation ? c : Real(0), f.material.packing))) pp.fail("initial.Phi", "must be below Phimax(c)");
    s.set_primitives(primitives_from(g, ShearRule{Phi, T, c, ulo, uhi, y0, H}));
    const Real Te = verify::simple_shear_temperature((uhi - ulo) / H, f.material);
    using S = std::decay_t<decltype(s)>;
    s.set_exact_error([Te](const S& sc) { return primitive_error(sc, flow::wT, [Te](Real, Real) { return Te; }, Te); });
  });
}

// A column released into vacuum in a closed box (robustness: vacuum, free surfaces, walls).
std::unique_ptr<Scene> build_dam_break(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Grid g = s.state().grid;
    const Real Phi = pp.real("initial.Phi"), T = pp.real("initial.T"), c = pp.real("initial.c");
    if (Phi >= phimax(c, s.setup().material.packing)) pp.fail("initial.Phi", "must be below Phimax(c)");
    const Real xw = g.x0 + pp.real("initial.column_width") * g.nx * g.dx;
    const Real yh = g.y0 + pp.real("initial.bed_height") * g.ny * g.dy;
    s.set_primitives(primitives_from(g, BlockRule{Phi, T, c, xw, yh}));
  });
}

// A right-going linear acoustic wave in the kinetic regime (smooth: the formal order). Uniform T stays
// uniform (it is only advected), so the wave runs at c_s = G sqrt(T) with the cell averages of
// Phi = Phi_a (1 + a cos(k (x - c_s t))), u = c_s a cos(k (x - c_s t)) as exact solution.
std::unique_ptr<Scene> build_acoustic(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const FlowSetup& f = s.setup();
    const Grid g = s.state().grid;
    const Real Pa = pp.real("initial.Phi"), T = pp.real("initial.T"), a = pp.real("initial.amplitude");
    if (Pa >= f.material.Phi0) pp.fail("initial.Phi", "the acoustic wave runs in the kinetic regime: Phi < Phi0");
    if (!(T > 0)) pp.fail("initial.T", "the acoustic wave needs T > 0");
    if (f.viscous || f.local_sources) pp.fail("flow.viscous", "the acoustic wave is inviscid: set flow.viscous = false and flow.local_sources = false");
    if (f.bc.lo[0] != BoundaryKind::Periodic) pp.fail("boundary.x", "the acoustic wave needs periodic x");
    const Real cs = kmath::sqrt(sound_speed2(Pa, T, 0, f.material));
    const Real L = g.nx * g.dx, k = 2 * 3.14159265358979323846 / L, x0 = g.x0, dx = g.dx;
    s.set_primitives(primitives_from(g, AcousticRule{Pa, a, cs, T, k, dx, x0}));
    using S = std::decay_t<decltype(s)>;
    s.set_exact_error([=](const S& sc) {
      const Real shift = x0 + cs * sc.state().time;
      return primitive_error(sc, flow::wPhi, [&](Real x, Real) { return Pa * (1 + a * cell_average_cos(k, dx, x - Real(0.5) * dx, shift)); },
                             Pa * a);
    });
  });
}

}  // namespace

std::vector<SceneDef> flow_scene_defs() {
  return {
      flow_def("haff", "homogeneous cooling without yield (MODEL 5.1): T(t) exact", build_cooling<false>),
      flow_def("haff-yield", "homogeneous cooling with yield (MODEL 5.2): finite-time extinction", build_cooling<true>),
      flow_def("shear", "simple shear between moving walls (MODEL 5.4): uniform T and Coulomb stress ratio", build_shear),
      flow_def("dam-break", "a column released into vacuum in a closed box (robustness, conservation)", build_dam_break),
      flow_def("acoustic", "a linear acoustic wave in the kinetic regime (smooth: formal order)", build_acoustic),
      flow_def("lithostatic", "a bed settling under gravity to the lithostatic profile (MODEL 5.3)", build_column<false>),
      flow_def("segregation-packing", "a segregating agitated column: the packing follows Phimax(c) (paper fig. 2)",
               build_column<true>),
  };
}

}  // namespace gf
