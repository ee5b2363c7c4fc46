// Initial states of the stiff and extreme cases that no verification scene can make: a single
// filled cell in vacuum, a bed in free fall above the floor, one cell of a different temperature in a
// uniform bed, and a bed with a sharp jump in the small-particle share. They have no exact solution;
// tests/test_extreme.cpp runs them for bounds and conservation.
#include <algorithm>
#include <string>

#include "scenes/flow_common.hpp"
#include "scenes/scene_builders.hpp"

namespace gf {

namespace {

// Initial states as per-cell rules (x, y) -> (Phi, ux, uy, T, c). Named functors, not lambdas:
// CUDA allows no device lambda inside the generic lambdas handed to build_flow (docs/portability.md).

// One cell (is, js) of (Phi, u, T) in vacuum.
struct SingleCellRule {
  Real Phi, T, c, ux, uy, x0, y0, dx, dy;
  int is, js;
  KOKKOS_INLINE_FUNCTION void operator()(Real x, Real y, Real* w) const {
    const bool in = int((x - x0) / dx) == is && int((y - y0) / dy) == js;
    w[0] = in ? Phi : Real(0); w[1] = in ? ux : Real(0); w[2] = in ? uy : Real(0); w[3] = in ? T : Real(0); w[4] = c;
  }
};

// Rows jlo <= j < jhi of (Phi, u, T), vacuum elsewhere.
struct LayerRule {
  Real Phi, T, c, ux, uy, y0, dy;
  int jlo, jhi;
  KOKKOS_INLINE_FUNCTION void operator()(Real, Real y, Real* w) const {
    const int j = int((y - y0) / dy);
    const bool in = j >= jlo && j < jhi;
    w[0] = in ? Phi : Real(0); w[1] = in ? ux : Real(0); w[2] = in ? uy : Real(0); w[3] = in ? T : Real(0); w[4] = c;
  }
};

// Uniform Phi at rest, T_spot in cell (is, js) and T elsewhere.
struct TemperatureSpotRule {
  Real Phi, T, Ts, c, x0, y0, dx, dy;
  int is, js;
  KOKKOS_INLINE_FUNCTION void operator()(Real x, Real y, Real* w) const {
    const bool spot = int((x - x0) / dx) == is && int((y - y0) / dy) == js;
    w[0] = Phi; w[1] = 0; w[2] = 0; w[3] = spot ? Ts : T; w[4] = c;
  }
};

// A bed below row jtop, c_lo below row jint and c_hi above it.
struct CJumpRule {
  Real Phi, T, c_lo, c_hi, y0, dy;
  int jtop, jint;
  KOKKOS_INLINE_FUNCTION void operator()(Real, Real y, Real* w) const {
    const int j = int((y - y0) / dy);
    const bool in = j < jtop;
    w[0] = in ? Phi : Real(0); w[1] = 0; w[2] = 0; w[3] = in ? T : Real(0); w[4] = j < jint ? c_lo : c_hi;
  }
};

// Index of the cell holding the fraction f of n cells (f = 1 is the last cell).
int cell_at_fraction(Real f, int n) { return std::min(n - 1, std::max(0, int(f * n))); }

void declare_spot(config::Schema& s) {
  s.real("initial.spot_x", 0.5, "x position of the special cell as a fraction of the domain width").min(0.0).max(1.0);
  s.real("initial.spot_y", 0.5, "y position of the special cell as a fraction of the domain height").min(0.0).max(1.0);
}

SceneDef extreme_def(const std::string& name, const std::string& summary, void (*declare_extra)(config::Schema&),
                     std::function<std::unique_ptr<Scene>(const config::Params&)> build) {
  SceneDef d = flow_def(name, summary, std::move(build));
  d.declare = [declare_extra](config::Schema& s) {
    declare_flow(s);
    declare_extra(s);
  };
  return d;
}

void check_below_packing(const config::Params& p, const FlowSetup& f, Real Phi, Real c) {
  if (Phi >= phimax(f.segregation ? c : Real(0), f.material.packing)) p.fail("initial.Phi", "must be below Phimax(c)");
}

// The uniform initial state of the extreme cases, checked below the packing limit.
struct InitialState {
  Real Phi, T, c, ux, uy;
};

InitialState read_initial_state(const config::Params& p, const FlowSetup& f) {
  const auto& v = p.real_list("initial.velocity");
  const InitialState st{p.real("initial.Phi"), p.real("initial.T"), p.real("initial.c"), v[0], v[1]};
  check_below_packing(p, f, st.Phi, st.c);
  return st;
}

// One cell of (Phi, T, c, velocity) in vacuum: every face of it is a vacuum front.
std::unique_ptr<Scene> build_single_cell(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Grid g = s.state().grid;
    const InitialState st = read_initial_state(pp, s.setup());
    const Real Phi = st.Phi, T = st.T, c = st.c, ux = st.ux, uy = st.uy;
    const int is = cell_at_fraction(pp.real("initial.spot_x"), g.nx), js = cell_at_fraction(pp.real("initial.spot_y"), g.ny);
    const Real x0 = g.x0, y0 = g.y0, dx = g.dx, dy = g.dy;
    s.set_primitives(primitives_from(g, SingleCellRule{Phi, T, c, ux, uy, x0, y0, dx, dy, is, js}));
  });
}

void declare_falling(config::Schema& s) {
  s.real("initial.drop_height", 0.5, "height of the gap below the bed as a fraction of the domain height").above(0.0).below(1.0);
}

// A full-width layer of bed_height (fraction of the domain) whose base is drop_height above the floor,
// vacuum below and above it: it falls freely and lands on the bottom wall.
std::unique_ptr<Scene> build_falling_bed(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Grid g = s.state().grid;
    const InitialState st = read_initial_state(pp, s.setup());
    const Real Phi = st.Phi, T = st.T, c = st.c, ux = st.ux, uy = st.uy;
    if (s.setup().bc.lo[1] != BoundaryKind::Wall) pp.fail("boundary.y", "the falling bed needs a floor (y walls)");
    const int jlo = cell_at_fraction(pp.real("initial.drop_height"), g.ny);
    const int jhi = jlo + std::max(1, int(pp.real("initial.bed_height") * g.ny + Real(0.5)));
    if (jhi > g.ny) pp.fail("initial.bed_height", "drop_height + bed_height must fit in the domain");
    const Real y0 = g.y0, dy = g.dy;
    s.set_primitives(primitives_from(g, LayerRule{Phi, T, c, ux, uy, y0, dy, jlo, jhi}));
  });
}

void declare_temperature_spot(config::Schema& s) {
  declare_spot(s);
  s.real("initial.T_spot", 1e-12, "temperature of the special cell [m^2/s^2] (initial.T everywhere else)").non_negative();
}

// Uniform Phi at rest with T = initial.T everywhere but one cell at T_spot: a temperature contrast of
// many decades across one face (conduction, pressure jump, yield viscosity at the tiny T).
std::unique_ptr<Scene> build_temperature_spot(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Grid g = s.state().grid;
    const Real Phi = pp.real("initial.Phi"), T = pp.real("initial.T"), Ts = pp.real("initial.T_spot");
    const Real c = pp.real("initial.c");
    check_below_packing(pp, s.setup(), Phi, c);
    if (!(Phi > 0)) pp.fail("initial.Phi", "the temperature spot sits in a filled bed: Phi > 0");
    const int is = cell_at_fraction(pp.real("initial.spot_x"), g.nx), js = cell_at_fraction(pp.real("initial.spot_y"), g.ny);
    const Real x0 = g.x0, y0 = g.y0, dx = g.dx, dy = g.dy;
    s.set_primitives(primitives_from(g, TemperatureSpotRule{Phi, T, Ts, c, x0, y0, dx, dy, is, js}));
  });
}

void declare_c_jump(config::Schema& s) {
  s.real("initial.c_upper", 1.0, "small-particle share above the interface (initial.c below it)").min(0.0).max(1.0);
  s.real("initial.interface_height", 0.375, "height of the c jump as a fraction of the domain height").above(0.0).below(1.0);
}

// A bed of uniform Phi on the floor up to bed_height with c = initial.c below interface_height and
// c_upper above: a discontinuity of c (and of Phimax(c)) that segregation drives against or with.
std::unique_ptr<Scene> build_c_jump(const config::Params& p) {
  return build_flow(p, [](const config::Params& pp, auto& s) {
    const Grid g = s.state().grid;
    const FlowSetup& f = s.setup();
    if (!f.segregation) pp.fail("segregation.enabled", "the c jump needs segregation on");
    if (f.bc.lo[1] != BoundaryKind::Wall) pp.fail("boundary.y", "the c jump bed needs a floor (y walls)");
    const Real Phi = pp.real("initial.Phi"), T = pp.real("initial.T");
    const Real c_lo = pp.real("initial.c"), c_hi = pp.real("initial.c_upper");
    check_below_packing(pp, f, Phi, c_lo);
    check_below_packing(pp, f, Phi, c_hi);
    const int jtop = std::max(1, int(pp.real("initial.bed_height") * g.ny + Real(0.5)));
    const int jint = cell_at_fraction(pp.real("initial.interface_height"), g.ny);
    if (jint >= jtop) pp.fail("initial.interface_height", "the c jump must lie inside the bed (below bed_height)");
    const Real y0 = g.y0, dy = g.dy;
    s.set_primitives(primitives_from(g, CJumpRule{Phi, T, c_lo, c_hi, y0, dy, jtop, jint}));
  });
}

}  // namespace

std::vector<SceneDef> extreme_scene_defs() {
  return {
      extreme_def("single-cell", "one filled cell in vacuum in a closed box (vacuum fronts on every face)", declare_spot,
                  build_single_cell),
      extreme_def("falling-bed", "a bed in free fall above the floor that lands (vacuum, impact)", declare_falling,
                  build_falling_bed),
      extreme_def("temperature-spot", "one cell at a temperature decades from its uniform neighbours",
                  declare_temperature_spot, build_temperature_spot),
      extreme_def("c-jump", "a segregating bed with a sharp jump of the small-particle share", declare_c_jump, build_c_jump),
  };
}

}  // namespace gf
