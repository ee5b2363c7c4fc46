// The paper's rotating tumbler (section 3; MODEL.md section 2): a drum of radius R, filled to 75% of
// its diameter with a perfectly mixed bed (c = 0.5) at rest in its lithostatic state, turning
// clockwise at 0.05 rev/s from t = 0. The drum wall is an embedded boundary (exact straight cuts),
// the grid a square around it with a margin of three cells.
#include <cmath>

#include "scenes/flow_common.hpp"
#include "scenes/scene_builders.hpp"

namespace gf {

namespace {

void declare_tumbler(config::Schema& s) {
  declare_flow(s);
  s.real("tumbler.radius", 0.05, "drum radius R [m]").positive();
  s.real("tumbler.fill_height", 0.75, "bed surface height above the drum bottom, as a fraction of the diameter")
      .above(0.0).below(1.0);
  s.real("tumbler.rotation_rps", 0.05, "rotation rate [rev/s]").non_negative();
  s.choice("tumbler.direction", "clockwise", {"clockwise", "counterclockwise"}, "sense of rotation");
  s.choice("tumbler.wall_friction", "noslip", {"noslip", "coulomb"},
           "drum wall: no-slip with the wall velocity, or Coulomb friction (tangential traction <= mu p)");
  s.real("tumbler.wall_friction_coefficient", 0.5, "Coulomb wall friction coefficient mu (wall_friction = coulomb)")
      .non_negative();
}

std::unique_ptr<Scene> build_tumbler(const config::Params& p) {
  FlowSetup f = flow_setup_from(p);
  const int n = p.integer("grid.nx");
  if (p.integer("grid.ny") != n) p.fail("grid.ny", "the tumbler grid is square: grid.ny must equal grid.nx");
  if (n < 16) p.fail("grid.nx", "the tumbler needs at least 16 cells across");
  if (!f.segregation) p.fail("segregation.enabled", "the tumbler case segregates: segregation.enabled must be true");
  const Real R = p.real("tumbler.radius");
  const Real L = 2 * R * n / (n - 6);  // three cells of margin on each side keep the wall off the edge
  f.grid.dx = f.grid.dy = f.grid.dz = L / n;
  f.grid.x0 = f.grid.y0 = -L / 2;
  f.bc.lo[0] = f.bc.hi[0] = f.bc.lo[1] = f.bc.hi[1] = BoundaryKind::Wall;
  f.drum = true;
  f.drum_wall = CircleWall{0, 0, R};
  const Real sense = p.str("tumbler.direction") == "clockwise" ? -1 : 1;
  f.omega = sense * 2 * 3.14159265358979323846 * p.real("tumbler.rotation_rps");
  f.wall_coulomb = p.str("tumbler.wall_friction") == "coulomb";
  f.wall_friction_coefficient = p.real("tumbler.wall_friction_coefficient");
  auto s = std::make_unique<FlowScene<true>>(f);
  // Lithostatic bed at rest below the surface y_s, mixed (c = 0.5): Phi from the pressure at depth.
  const Real c = p.real("initial.c"), ys = -R + 2 * R * p.real("tumbler.fill_height");
  const Material mat = f.material;
  const Real Pm = phimax(c, mat.packing), gabs = std::sqrt(f.gravity[0] * f.gravity[0] + f.gravity[1] * f.gravity[1]);
  const Grid g = f.grid;
  Kokkos::View<Real*, HostSpace> rows_h("tumbler_rows", g.ny);
  for (int j = 0; j < g.ny; ++j) {
    const Real depth = ys - (g.y0 + (j + 0.5) * g.dy);
    rows_h(j) = depth > 0 ? lithostatic_Phi(lithostatic_p_at_depth(depth, Pm, mat, gabs), Pm, mat) : Real(0);
  }
  auto rows = Kokkos::create_mirror_view_and_copy(MemSpace(), rows_h);
  const Real y0 = g.y0, dy = g.dy;
  s->set_primitives(primitives_from(g, KOKKOS_LAMBDA(Real, Real y, Real * w) {
    const int j = int((y - y0) / dy);
    w[0] = rows(j); w[1] = 0; w[2] = 0; w[3] = 0; w[4] = c;
  }));
  return s;
}

}  // namespace

SceneDef tumbler_scene_def() {
  SceneDef d = flow_def("tumbler", "the paper's rotating tumbler: segregation of a binary bed in a drum", build_tumbler);
  d.declare = declare_tumbler;
  d.postprocess = "scripts/plot_tumbler.py";
  return d;
}

}  // namespace gf
