// The frozen-flow segregation scenes: a column (MODEL.md 5.5), its diffusive steady state (5.6) and
// a periodic band under gravity at an angle to the grid. Each prescribes uniform Phi and T, sets its
// boundaries and its exact solution; the scheme is the same SegregationScene in all three.
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "physics/segregation_scene.hpp"
#include "scenes/scene_builders.hpp"
#include "verify/exact_solutions.hpp"
#include "verify/segregation_band.hpp"

namespace gf {

namespace {

void declare_segregation_common(config::Schema& s, const std::vector<double>& direction) {
  s.section("segregation", "frozen flow: uniform Phi and T prescribed, only phi evolves");
  s.choice("segregation.law", "temperature", {"temperature", "shear_rate"},
           "what drives segregation; a frozen flow has no shear rate: temperature only");
  s.real("segregation.S0", 1.5, "segregation constant [s^2/m]").non_negative();
  s.real("segregation.gravity", 9.81, "magnitude of gravity [m/s^2]").positive();
  s.real_list("segregation.gravity_direction", direction, 2, "direction of gravity (normalised by the code)");
  s.real("segregation.Phi", 0.6, "prescribed uniform packing Phi").positive().below(1.0);
  s.real("segregation.T", 4.6182e-3, "prescribed uniform temperature [m^2/s^2] (q = S0 sqrt(T) |g| = 1 m/s)")
      .non_negative();
  s.choice("segregation.limiter", "mc", {"minmod", "vanleer", "mc"}, "slope limiter of the MUSCL reconstruction of c");
}

// Fills the parts every segregation scene reads the same way.
SegregationSetup common_setup(const config::Params& p) {
  SegregationSetup s;
  if (p.str("segregation.law") != "temperature")
    p.fail("segregation.law", "the frozen-flow scenes prescribe T and no velocity field: only the temperature law applies");
  s.grid = grid_from(p);
  const auto dir = p.real_list("segregation.gravity_direction");
  const Real norm = std::hypot(dir[0], dir[1]);
  if (!(norm > 0)) p.fail("segregation.gravity_direction", "must not be zero");
  const Real g = p.real("segregation.gravity");
  s.gx = g * dir[0] / norm;
  s.gy = g * dir[1] / norm;
  s.S0 = p.real("segregation.S0");
  const Real Phi = p.real("segregation.Phi"), T = p.real("segregation.T");
  s.Phi = [Phi](Real, Real) { return Phi; };
  s.T = [T](Real, Real) { return T; };
  s.cfl = p.real("time.cfl");
  if (s.cfl > 0.5) p.fail("time.cfl", "the segregation scheme keeps 0 <= phi <= Phi only for cfl <= 0.5");
  const std::string lim = p.str("segregation.limiter");
  s.limiter = lim == "minmod" ? Limiter::MinMod : (lim == "vanleer" ? Limiter::VanLeer : Limiter::MC);
  return s;
}

// q = S0 sqrt(T) |g| > 0, or exit 2 naming the factor that is zero (|g| > 0 by the schema).
void require_segregation_speed(const config::Params& p, const std::string& what) {
  if (!(p.real("segregation.S0") > 0)) p.fail("segregation.S0", what + " needs q = S0 sqrt(T) |g| > 0: S0 must be > 0");
  if (!(p.real("segregation.T") > 0)) p.fail("segregation.T", what + " needs q = S0 sqrt(T) |g| > 0: T must be > 0");
}

Real segregation_speed_of(const config::Params& p) {
  return verify::segregation_speed(p.real("segregation.S0"), p.real("segregation.T"), p.real("segregation.gravity"));
}

// Column along y: periodic in x, walls at the bottom and top, gravity straight down.
void column_boundaries(SegregationSetup& s, const config::Params& p) {
  const auto dir = p.real_list("segregation.gravity_direction");
  if (dir[0] != 0 || !(dir[1] < 0))
    p.fail("segregation.gravity_direction", "the column needs gravity along -y, e.g. [0, -1]");
  require_segregation_speed(p, "the column");
  s.bc.lo[1] = s.bc.hi[1] = BoundaryKind::Wall;
}

}  // namespace

SceneDef segregation_column_scene_def() {
  SceneDef d;
  d.name = "segregation-column";
  d.summary = "mixed column segregating with the flow frozen: two shocks meeting at t = H/q (MODEL 5.5)";
  d.declare = [](config::Schema& s) {
    declare_segregation_common(s, {0.0, -1.0});
    s.real("segregation.c0", 0.4, "initial uniform small-particle share c").min(0.0).max(1.0);
  };
  d.build = [](const config::Params& p) -> std::unique_ptr<Scene> {
    SegregationSetup s = common_setup(p);
    column_boundaries(s, p);
    const Real c0 = p.real("segregation.c0"), y0 = p.real("grid.y0");
    s.c_initial = [c0](Real, Real) { return c0; };
    const verify::SegregationColumn col(p.real("grid.ly"), segregation_speed_of(p), c0);
    s.c_exact = [col, y0](Real, Real y, Real t) { return col.c(y - y0, t); };
    s.c_exact_cell = [col, y0](Real, Real, Real ya, Real yb, Real t) { return col.cell_average(ya - y0, yb - y0, t); };
    return std::make_unique<SegregationScene>(s);
  };
  return d;
}

SceneDef segregation_diffusive_scene_def() {
  SceneDef d;
  d.name = "segregation-diffusive";
  d.summary = "segregating column with diffusive remixing, run to its steady profile (MODEL 5.6)";
  d.declare = [](config::Schema& s) {
    declare_segregation_common(s, {0.0, -1.0});
    s.real("segregation.c0", 0.4, "initial uniform small-particle share c").above(0.0).below(1.0);
    s.real("segregation.diffusivity", 0.1, "remixing diffusivity D [m^2/s] (Pe = q H / D)").positive();
    s.real("segregation.solver_rtol", 1e-10, "relative residual of the implicit remixing solve").positive().below(1.0);
  };
  d.build = [](const config::Params& p) -> std::unique_ptr<Scene> {
    SegregationSetup s = common_setup(p);
    column_boundaries(s, p);
    const Real c0 = p.real("segregation.c0"), y0 = p.real("grid.y0"), H = p.real("grid.ly");
    const Real q = segregation_speed_of(p), D = p.real("segregation.diffusivity");
    s.c_initial = [c0](Real, Real) { return c0; };
    s.diffusivity = D;
    s.remixing_solve.rtol = p.real("segregation.solver_rtol");
    s.c_exact = [=](Real, Real y, Real) { return verify::diffusive_steady_c(y - y0, H, q, D, c0); };
    return std::make_unique<SegregationScene>(s);
  };
  return d;
}

// Gravity along integer (a, b) with gcd 1 on a square: a function of s = x . n (n = -g/|g|) with
// period L = lx / sqrt(a^2 + b^2) is doubly periodic, since shifts by lx in x or y change s by -a L
// resp. -b L.
SceneDef segregation_tilted_scene_def() {
  SceneDef d;
  d.name = "segregation-tilted";
  d.summary = "periodic band of small particles under gravity at an angle to the grid: 1D shock + fan along g";
  d.declare = [](config::Schema& s) {
    declare_segregation_common(s, {1.0, -2.0});
    s.real("tilted.band_width", 0.5, "width of the band of small particles, as a fraction of the period along g")
        .above(0.0)
        .below(1.0);
    s.real("tilted.band_offset", 0.0, "s = x . n of the band's lower edge [m] (n = -g/|g|)");
    s.real_list("segregation.velocity", {0.0, 0.0}, 2, "prescribed uniform velocity [m/s] (translates the solution)");
  };
  d.build = [](const config::Params& p) -> std::unique_ptr<Scene> {
    SegregationSetup s = common_setup(p);
    const auto dir = p.real_list("segregation.gravity_direction");
    const long a = std::lround(dir[0]), b = std::lround(dir[1]);
    if (dir[0] != Real(a) || dir[1] != Real(b) || std::abs(a) > 64 || std::abs(b) > 64 || std::gcd(a, b) != 1)
      p.fail("segregation.gravity_direction",
             "must be integers (a, b) with gcd 1 (|a|, |b| <= 64) for a doubly periodic band");
    const Real lx = p.real("grid.lx");
    if (std::fabs(p.real("grid.ly") - lx) > 1e-12 * lx)
      p.fail("grid.ly", "the tilted band needs a square domain (ly = lx)");
    const Real q = segregation_speed_of(p);
    if (!(q > 0)) require_segregation_speed(p, "the band");
    const Real r = std::hypot(Real(a), Real(b)), nx = -a / r, ny = -b / r;
    const Real L = lx / r;
    const verify::SegregationBand band(L, p.real("tilted.band_width") * L, q, p.real("tilted.band_offset"));
    if (p.real("time.t_end") > band.valid_until())
      p.fail("time.t_end", "the exact solution holds until the fan meets a shock, t = " +
                               std::to_string(band.valid_until()) + " s");
    const auto u = p.real_list("segregation.velocity");
    s.ux = u[0];
    s.uy = u[1];
    s.c_initial = [band, nx, ny](Real x, Real y) { return band.c(x * nx + y * ny, 0); };
    const Real ux = s.ux, uy = s.uy;
    s.c_exact = [=](Real x, Real y, Real t) { return band.c((x - ux * t) * nx + (y - uy * t) * ny, t); };
    return std::make_unique<SegregationScene>(s);
  };
  return d;
}

}  // namespace gf
