#pragma once
// Everything a flow scene needs, as plain values (built from the case file by scenes/).
#include <string>

#include "kernels/closures.hpp"
#include "kernels/cutcell.hpp"
#include "kernels/reconstruct.hpp"
#include "mesh/boundary.hpp"

namespace gf {

enum class ViscousStress : int { Symmetric = 0, Gradient = 1 };
enum class WallSlip : int { NoSlip = 0, FreeSlip = 1 };
// What sets the segregation speed (kernels/segregation.hpp): sqrt(T) (MODEL.md) or the shear rate.
enum class SegregationLaw : int { Temperature = 0, ShearRate = 1 };

struct FlowSetup {
  Grid grid;
  Boundaries bc;
  // Plane walls: slip condition and tangential wall velocity [m/s] per side (lo/hi of x, y).
  WallSlip wall_slip[2][2] = {{WallSlip::NoSlip, WallSlip::NoSlip}, {WallSlip::NoSlip, WallSlip::NoSlip}};
  Real wall_velocity[2][2] = {{0, 0}, {0, 0}};
  Material material{0.56, 0.1, 8e-4, 371, 2e-3, PackingModel{}};
  Regularisation reg{1e-12};
  Real gravity[2] = {0, -9.81};
  Real cfl = 0.4;
  Limiter limiter = Limiter::MC;
  ViscousStress stress = ViscousStress::Symmetric;
  // Pressure: explicit in the HLLC flux (acoustic time step), or implicit (the all-speed step of
  // flow_allspeed.hpp: the step follows the flow).
  bool implicit_pressure = false;
  bool viscous = true;        // implicit viscous stress and conduction
  bool local_sources = true;  // viscous heating and collisional dissipation of T
  // Below Phi_vacuum: velocity and T are taken as 0, HLL replaces HLLC. Dust above it moves and is
  // heated, and the viscous heating per unit mass, eta0 sqrt(T) G |grad u|^2, does not fall with Phi:
  // with a threshold as low as 1e-10 the drum's lightest dust heats itself to T ~ 10 m^2/s^2, expands
  // at metres per second and collapses the implicit step, hence 1e-6.
  Real Phi_vacuum = 1e-6;
  Real Phi_mass_floor = 1e-6; // floor of Phi in the implicit solves' mass term
  Real solver_rtol = 1e-9;
  int solver_max_iterations = 1000;
  // Start the implicit solves from the explicit state plus the implicit rates of the last two steps
  // extrapolated (else from the explicit state alone).
  bool extrapolate_guess = true;
  // Embedded drum wall (a circle; the material is inside) rotating at omega [rad/s, > 0 counter-
  // clockwise] about its centre: no-slip wall velocity omega x r. Plane boundaries then lie outside.
  bool drum = false;
  CircleWall drum_wall{0, 0, 1};
  Real omega = 0;
  // Drum wall friction: no-slip (default), or Coulomb: the tangential wall traction is at most
  // wall_friction_coefficient * p (sliding beyond), the wall stays impermeable either way.
  bool wall_coulomb = false;
  Real wall_friction_coefficient = 0.5;
  // Segregation (compiled in only when the scene asks for it).
  bool segregation = false;
  SegregationLaw segregation_law = SegregationLaw::Temperature;
  Real S0 = 1.5;                            // temperature law: q = S0 sqrt(T) |g|
  Real shear_rate_coefficient = 3.604365338911716e-4;  // shear-rate law: q = S gamma_dot, S [m] (0.26 d_s ln 2, d_s = 2 mm)
  // Diffusive remixing (kernels/segregation.hpp), 0: none. Temperature law: D = remixing_length
  // sqrt(T); shear-rate law: D = remixing_area gamma_dot (C_D dbar^2 [m^2]).
  Real remixing_length = 0;
  Real remixing_area = 0;
};

// g / |g| (0 without gravity): the direction the shear-rate law segregates along.
inline void gravity_direction(const FlowSetup& s, Real (&n)[2]) {
  const Real gabs = kmath::sqrt(s.gravity[0] * s.gravity[0] + s.gravity[1] * s.gravity[1]);
  for (int d = 0; d < 2; ++d) n[d] = gabs > 0 ? s.gravity[d] / gabs : Real(0);
}

}  // namespace gf
