#include "physics/advection_scene.hpp"
#include "scenes/scene_builders.hpp"

namespace gf {

SceneDef advection_scene_def() {
  SceneDef d;
  d.name = "advection";
  d.summary = "smooth Phi, phi advected by a uniform velocity on a periodic grid (exact solution)";
  d.declare = [](config::Schema& s) {
    s.real_list("advection.velocity", {1.0, 0.5}, 2, "prescribed uniform velocity [m/s]");
    s.choice("advection.limiter", "mc", {"minmod", "vanleer", "mc"}, "slope limiter of the MUSCL reconstruction");
    s.real("advection.Phi_mean", 0.5, "mean of Phi").min(0.0).max(1.0);
    s.real("advection.Phi_amp", 0.1, "amplitude of the sin(kx x) sin(ky y) part of Phi").min(0.0);
    s.real("advection.phi_mean", 0.2, "mean of phi").min(0.0).max(1.0);
    s.real("advection.phi_amp", 0.1, "amplitude of the cos(kx x) cos(ky y) part of phi").min(0.0);
    s.integer("advection.waves_x", 1, "wave number in x (periods across the domain)").min(1);
    s.integer("advection.waves_y", 1, "wave number in y").min(1);
  };
  d.build = [](const config::Params& p) -> std::unique_ptr<Scene> {
    AdvectionSetup a;
    a.grid = grid_from(p);
    const auto v = p.real_list("advection.velocity");
    a.ux = v[0];
    a.uy = v[1];
    a.cfl = p.real("time.cfl");
    const std::string lim = p.str("advection.limiter");
    a.limiter = lim == "minmod" ? Limiter::MinMod : (lim == "vanleer" ? Limiter::VanLeer : Limiter::MC);
    a.Phi_mean = p.real("advection.Phi_mean");
    a.Phi_amp = p.real("advection.Phi_amp");
    a.phi_mean = p.real("advection.phi_mean");
    a.phi_amp = p.real("advection.phi_amp");
    a.waves_x = p.integer("advection.waves_x");
    a.waves_y = p.integer("advection.waves_y");
    if (a.Phi_mean - a.Phi_amp < 0 || a.Phi_mean + a.Phi_amp >= 1)
      p.fail("advection.Phi_amp", "Phi_mean +- Phi_amp must stay within [0, 1)");
    if (a.phi_mean - a.phi_amp < 0 || a.phi_mean + a.phi_amp > a.Phi_mean - a.Phi_amp)
      p.fail("advection.phi_amp", "phi must stay within [0, Phi]: need phi_mean + phi_amp <= Phi_mean - Phi_amp");
    return std::make_unique<AdvectionScene>(a);
  };
  return d;
}

}  // namespace gf
