#include "scenes/flow_common.hpp"

#include <cmath>

namespace gf {

void declare_flow(config::Schema& s) {
  s.real("material.Phi0", 0.56, "packing above which the yield pressure acts").above(0.0).below(1.0);
  s.real("material.T0", 0.1, "yield pressure scale T0 [m^2/s^2]").positive();
  s.real("material.eta0", 8e-4, "viscosity coefficient eta0 [m]").non_negative();
  s.real("material.eps0", 371.0, "dissipation coefficient eps0 [1/m]").positive();
  s.real("material.lambda0", 2e-3, "conductivity coefficient lambda0 [m]").non_negative();
  s.choice("material.packing", "mixture", {"mixture", "constant"},
           "maximum packing: the binary-mixture closure Phimax(c) of MODEL.md or a constant");
  s.real("material.Phimax", 0.632, "constant maximum packing (packing = constant)").above(0.0).below(1.0);
  s.real("material.Pm", 0.632, "Phimax of a pure phase (mixture closure)").above(0.0).below(1.0);
  s.real("material.dP", 0.048, "excess packing at the peak (mixture closure)").non_negative();
  s.real("material.cs", 0.3, "small-particle share at the peak (mixture closure)").above(0.0).below(1.0);
  s.real_list("flow.gravity", {0.0, -9.81}, 2, "gravity vector [m/s^2]");
  s.choice("flow.limiter", "mc", {"minmod", "vanleer", "mc"}, "slope limiter of the MUSCL reconstruction");
  s.choice("flow.viscous_stress", "symmetric", {"symmetric", "gradient"},
           "tau = eta (grad u + grad u^T) (objective, default) or the paper's literal eta grad u");
  s.choice("flow.pressure", "explicit", {"explicit", "implicit"},
           "pressure in the explicit HLLC flux (acoustic time step) or implicit (all-speed step: the step "
           "follows the flow)");
  s.boolean("flow.viscous", true, "implicit viscous stress and heat conduction");
  s.boolean("flow.local_sources", true, "viscous heating and collisional dissipation of T");
  s.real("flow.T_floor", 1e-20, "floor of T in the yield transport coefficients (caps eta ~ eta0 p_y / sqrt(T_floor)) [m^2/s^2]").positive();
  s.real("flow.Phi_vacuum", 1e-6,
         "below this Phi a cell is vacuum: u = T = 0, HLL replaces HLLC (lighter dust that moves heats itself)")
      .positive()
      .below(1e-3);
  s.real("flow.Phi_mass_floor", 1e-6, "floor of Phi in the implicit solves' mass term").positive().below(0.1);
  s.real("flow.solver_rtol", 1e-9, "relative residual of the implicit solves (CG)").positive().below(1.0);
  s.choice("flow.solver_guess", "extrapolated", {"extrapolated", "explicit"},
           "start of the implicit solves: the explicit state plus the last two steps' implicit rates "
           "extrapolated, or the explicit state");
  s.integer("flow.solver_max_iterations", 1000, "CG iteration limit of the implicit solves").min(1);
  s.choice("boundary.x", "periodic", {"periodic", "wall"}, "x boundaries");
  s.choice("boundary.y", "wall", {"periodic", "wall"}, "y boundaries");
  s.choice("boundary.wall_slip", "no-slip", {"no-slip", "free-slip"}, "viscous condition on plane walls");
  s.real("boundary.wall_velocity_ylo", 0.0, "tangential (x) velocity of the bottom wall [m/s]");
  s.real("boundary.wall_velocity_yhi", 0.0, "tangential (x) velocity of the top wall [m/s]");
  s.boolean("segregation.enabled", false, "solve the small-particle equation (31)/(32)");
  s.choice("segregation.law", "temperature", {"temperature", "shear_rate"},
           "what drives segregation: the granular temperature, q = S0 sqrt(T) |g| (MODEL.md), or the shear rate, "
           "w = S gamma_dot (1 - c) along g (Fan et al. 2014; Schlick et al. 2015; gamma_dot = sqrt(2 D':D') of the "
           "in-plane deviatoric strain rate), with remixing D = C_D dbar^2 gamma_dot");
  s.real("segregation.S0", 1.5, "segregation strength S0 of the temperature law [s^2/m]").non_negative();
  // 0.26 d_s ln(d_l / d_s) for the paper's radius ratio 2 as 2 mm / 4 mm glass beads: 3.6044e-4 m.
  s.real("segregation.shear_rate_coefficient", 0.26 * 2e-3 * std::log(2.0),
         "S = 0.26 d_s ln(d_l / d_s) of the shear-rate law [m] (Fan et al. 2014; default: 2 mm / 4 mm glass beads, "
         "the paper's radius ratio 2)")
      .non_negative();
  s.boolean("segregation.remixing", false,
            "diffusive remixing D = C_D dbar^2 gamma_dot (Fan et al. 2014): the measured shear rate under the "
            "shear-rate law, else gamma_dot = sqrt(T) / l of the model's steady shear (l = sqrt(3 eta0 / (2 eps0)))");
  s.real("segregation.remixing_coefficient", 0.042, "C_D of the remixing law (Fan et al. 2014: 0.042)").positive();
  s.real("segregation.grain_diameter", 1.5e-3, "mean grain diameter dbar of the remixing law [m] (MODEL.md: 1.5 mm)")
      .positive();
  s.real("initial.Phi", 0.5, "initial volume fraction (uniform scenes; mean of the bed elsewhere)").min(0.0).below(1.0);
  s.real("initial.T", 0.0, "initial granular temperature [m^2/s^2]").non_negative();
  s.real("initial.c", 0.5, "initial small-particle share c = phi/Phi").min(0.0).max(1.0);
  s.real_list("initial.velocity", {0.0, 0.0}, 2, "initial velocity [m/s]");
  s.real("initial.bed_height", 0.5, "height of the bed / column as a fraction of the domain height").above(0.0).max(1.0);
  s.real("initial.column_width", 1.0, "width of the released column as a fraction of the domain width").above(0.0).max(1.0);
  s.choice("initial.state", "uniform", {"uniform", "equilibrium"},
           "lithostatic: start from a uniform bed (settles) or from the discrete equilibrium (stays at rest)");
  s.real("initial.amplitude", 1e-6, "relative amplitude of the acoustic wave").positive().below(0.1);
}

FlowSetup flow_setup_from(const config::Params& p) {
  FlowSetup f;
  f.grid = grid_from(p);
  Material& m = f.material;
  m.Phi0 = p.real("material.Phi0");
  m.T0 = p.real("material.T0");
  m.eta0 = p.real("material.eta0");
  m.eps0 = p.real("material.eps0");
  m.lambda0 = p.real("material.lambda0");
  m.packing.constant = p.str("material.packing") == "constant";
  m.packing.value = p.real("material.Phimax");
  m.packing.Pm = p.real("material.Pm");
  m.packing.dP = p.real("material.dP");
  m.packing.cs = p.real("material.cs");
  const Real pm_min = m.packing.constant ? m.packing.value : m.packing.Pm;
  if (m.Phi0 >= pm_min) p.fail("material.Phi0", "must be below the maximum packing (" + std::to_string(pm_min) + ")");
  if (!m.packing.constant && m.packing.Pm + m.packing.dP >= 1) p.fail("material.dP", "Pm + dP must stay below 1");
  const auto& g = p.real_list("flow.gravity");
  f.gravity[0] = g[0];
  f.gravity[1] = g[1];
  const std::string lim = p.str("flow.limiter");
  f.limiter = lim == "minmod" ? Limiter::MinMod : (lim == "vanleer" ? Limiter::VanLeer : Limiter::MC);
  f.stress = p.str("flow.viscous_stress") == "gradient" ? ViscousStress::Gradient : ViscousStress::Symmetric;
  f.implicit_pressure = p.str("flow.pressure") == "implicit";
  f.viscous = p.boolean("flow.viscous");
  f.local_sources = p.boolean("flow.local_sources");
  f.reg.T_floor = p.real("flow.T_floor");
  f.Phi_vacuum = p.real("flow.Phi_vacuum");
  f.Phi_mass_floor = p.real("flow.Phi_mass_floor");
  f.solver_rtol = p.real("flow.solver_rtol");
  f.solver_max_iterations = p.integer("flow.solver_max_iterations");
  f.extrapolate_guess = p.str("flow.solver_guess") == "extrapolated";
  f.cfl = p.real("time.cfl");
  const BoundaryKind bx = parse_boundary_kind(p.str("boundary.x")), by = parse_boundary_kind(p.str("boundary.y"));
  f.bc.lo[0] = f.bc.hi[0] = bx;
  f.bc.lo[1] = f.bc.hi[1] = by;
  const WallSlip slip = p.str("boundary.wall_slip") == "free-slip" ? WallSlip::FreeSlip : WallSlip::NoSlip;
  for (auto& d : f.wall_slip) d[0] = d[1] = slip;
  f.wall_velocity[1][0] = p.real("boundary.wall_velocity_ylo");
  f.wall_velocity[1][1] = p.real("boundary.wall_velocity_yhi");
  f.segregation = p.boolean("segregation.enabled");
  f.S0 = p.real("segregation.S0");
  const bool shear = p.str("segregation.law") == "shear_rate";
  if (shear && !f.segregation) p.fail("segregation.law", "the shear-rate law needs segregation.enabled = true");
  f.segregation_law = shear ? SegregationLaw::ShearRate : SegregationLaw::Temperature;
  f.shear_rate_coefficient = p.real("segregation.shear_rate_coefficient");
  if (p.boolean("segregation.remixing")) {
    if (!f.segregation) p.fail("segregation.remixing", "remixing needs segregation.enabled = true");
    const Real d = p.real("segregation.grain_diameter");
    const Real area = p.real("segregation.remixing_coefficient") * d * d;  // C_D dbar^2
    if (shear) {
      f.remixing_area = area;
    } else {
      if (!(m.eta0 > 0)) p.fail("material.eta0", "remixing's shear rate sqrt(T) / l needs eta0 > 0");
      const Real l = std::sqrt(3 * m.eta0 / (2 * m.eps0));  // gamma_dot = sqrt(T) / l at steady shear
      f.remixing_length = area / l;
    }
  }
  return f;
}

SceneDef flow_def(const std::string& name, const std::string& summary,
                  std::function<std::unique_ptr<Scene>(const config::Params&)> build) {
  SceneDef d;
  d.name = name;
  d.summary = summary;
  d.declare = declare_flow;
  d.build = std::move(build);
  return d;
}

}  // namespace gf
