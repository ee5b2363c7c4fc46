#pragma once
// Point pieces of the all-speed pressure step (src/physics/flow/flow_allspeed.hpp): what crosses one
// face between a left cell L and a right cell R along direction d (normal from L to R, spacing h).
// Momentum is Phi u per unit material density, so its pressure gradient has the constant coefficient 1.
#include "kernels/eos_inverse.hpp"
#include "kernels/hydrostatic.hpp"
#include "kernels/math.hpp"

namespace gf {

// The volume fraction gravity moves across a face: the two cells' mean (the explicit scheme's
// discrete lithostatic balance p_R - p_L = g_d h (Phi_L + Phi_R) / 2 is then the implicit step's
// rest state too), at most twice the cell gravity takes it from (R for g_d < 0). The cap keeps the
// explicit part of the mass flux from draining a thin layer over a dense one faster than
// 2 |g_d| dt^2 / h of its content, and moves nothing out of a vacuum cell (Phi <= Phi_vacuum: no
// material in the model's sense, and below the free-fall limit of the step's size).
KOKKOS_INLINE_FUNCTION Real gravity_face_Phi(Real Phi_L, Real Phi_R, Real g_d, Real Phi_vacuum) {
  const Real upstream = g_d < 0 ? Phi_R : Phi_L;
  return upstream > Phi_vacuum ? min2(Real(0.5) * (Phi_L + Phi_R), 2 * upstream) : Real(0);
}

// dPhi/dp of a cell (its compliance; 1/c^2 for a cell with pressure), or 1e300 for a pressureless
// one (p = T = 0 below Phi0: any Phi up to Phi0 has p = 0, its sound speed is zero).
KOKKOS_INLINE_FUNCTION Real pressure_compliance(Real Phi, Real p, Real T, Real Pm, Real Phi0, Real T0) {
  if (Phi < Phi0 && !(p > 0) && !(T > 0)) return Real(1e300);
  return dPhi_dpressure(p, T, Pm, Phi0, T0);
}

// Does the pressure solve take the face? Only where the step does not resolve the sound on either
// side: acoustic CFL dt c / h >= 0.1 in both cells, i.e. compliance <= 100 dt^2 / h^2 (the packed
// bed at the flow's step, a hot gas at a large one). Across every other face (the free surface,
// dust, a dilute flow whose sound the step resolves) pressure and gravity act on the momentum only,
// as in the explicit scheme, and mass crosses by advection, so the viscous (yield) stress that
// holds the momentum holds the mass too. Taken into the pressure solve, which is inviscid, their
// pushes moved mass that no stress could stop: the top row rested only pressureless, without yield
// strength, the partly filled cells of the drum's staircase surface drained through it, and the
// surface slid at 18 degrees (the explicit drum holds to 25).
KOKKOS_INLINE_FUNCTION bool pressure_solve_face(Real compliance_L, Real compliance_R, Real dt2_h2) {
  const Real limit = 100 * dt2_h2;
  return compliance_L <= limit && compliance_R <= limit;
}

// A free surface: dense enough for a yield pressure (Phi >= Phi0) on one side only.
KOKKOS_INLINE_FUNCTION bool free_surface(Real Phi_L, Real Phi_R, Real Phi0) { return (Phi_L >= Phi0) != (Phi_R >= Phi0); }

// A free-surface face outside the pressure solve, its two cells not closing in on each other (a
// layer landing on a bed is a contact: shared by mass), acts on them separately, through a face pressure p_f:
// cell L gets 0.5 Phi_L g_d + (p_L - p_f) / h, cell R 0.5 Phi_R g_d + (p_f - p_R) / h (each its half
// weight and its pressure against the face; the pair's impulse is the face's, Phi_f g_d - dp / h).
// p_f is the smaller of the two sides' hydrostatic extrapolations to the face, and at least 0 (no
// tension): both halves vanish in the discrete lithostatic balance p_L - p_R = g_d h (Phi_L + Phi_R)
// / 2, a dense cell under an empty one rests with half its weight at its centre, p = |g| h Phi / 2
// (the explicit scheme's rest state), and a free surface (p_f = 0) pushes only the side whose
// pressure it holds (shared by mass as across the solve's faces, the push of a dense cell on the
// drum's staircase surface, held there by the yield stress, would fling the dust beside it off).
// skin_load adds to the upper cell's extrapolation: a resting skin's content lies on its low face, so
// it reaches the face with its whole weight, not half (the other half, times resting_skin_fraction).
KOKKOS_INLINE_FUNCTION Real explicit_face_pressure(Real Phi_L, Real Phi_R, Real p_L, Real p_R, Real g_d, Real h,
                                                   Real skin_load = 0) {
  const Real from_L = p_L + Real(0.5) * Phi_L * g_d * h + (g_d > 0 ? skin_load : Real(0));
  const Real from_R = p_R - Real(0.5) * Phi_R * g_d * h + (g_d < 0 ? skin_load : Real(0));
  return max2(min2(from_L, from_R), Real(0));
}

// How much a dilute cell lies at rest on a dense one (the upper and lower cells along g, in the
// face's normal frame), in [0, 1]: at rest only (the explicit scheme's stillness, kernels/
// hydrostatic.hpp), faded out as the skin nears Phi0; the cell under it counts from Phi0 on, not
// faded in as in the explicit scheme (a top row just above Phi0, inside that fade, would never come
// to rest; the face switches at Phi0 anyway, free_surface). Such a skin's content lies on its low
// face, so the face carries its whole weight (the skin_load of explicit_face_pressure), the dense
// cell carries that and its own half weight (resting_support), and the two are no contact even as
// they close in. Without it a pressureless skin has no rest state on a settled top row: the face
// holds half its weight, the row pushes up against the rest, and the two meet as a contact whose
// velocities (skin down, row up) cancel in the face's mean: a stationary creep that moves no mass.
KOKKOS_INLINE_FUNCTION Real resting_skin_fraction(const CellPrim& upper, const CellPrim& lower, Real g_d, Real h,
                                                  Real Phi0) {
  if (g_d == 0) return 0;
  const Real fades = lower.Phi >= Phi0 ? dilute_fade(upper.Phi, Phi0) : Real(0);
  return fades > 0 ? stillness(upper, lower, g_d, h) * fades : Real(0);
}

// The pressure a dense cell under a resting skin (or vacuum) pushes its free-surface face with, in
// the proportion rest (resting_skin_fraction): at least its half weight plus the skin's weight, the
// explicit scheme's resting_pressure (a top row between Phi0 and the packing that carries its half
// weight has no other rest state).
KOKKOS_INLINE_FUNCTION Real resting_support(Real Phi, Real p, Real skin_weight, Real rest, Real g_d, Real h) {
  return p + rest * max2(Real(0.5) * kmath::fabs(g_d) * Phi * h + skin_weight - p, Real(0));
}

KOKKOS_INLINE_FUNCTION Real explicit_face_push_left(Real Phi_L, Real p_L, Real p_f, Real g_d, Real h) {
  return Real(0.5) * Phi_L * g_d + (p_L - p_f) / h;
}
KOKKOS_INLINE_FUNCTION Real explicit_face_push_right(Real Phi_R, Real p_R, Real p_f, Real g_d, Real h) {
  return Real(0.5) * Phi_R * g_d + (p_f - p_R) / h;
}

// The pushes of a free-surface face outside the pressure solve on its left cell L (A) and right cell
// R (B), which come in as a contact's (shared by mass) and go out as the face's: each cell against
// the face pressure, a resting skin's whole weight on it and the dense cell under it carrying that;
// closing in, still the contact, except in the proportion the skin rests.
KOKKOS_INLINE_FUNCTION void free_surface_pushes(const CellPrim& L, const CellPrim& R, Real g_d, Real h, Real Phi0,
                                                Real& A, Real& B) {
  const Real rest = g_d < 0 ? resting_skin_fraction(R, L, g_d, h, Phi0) : resting_skin_fraction(L, R, g_d, h, Phi0);
  const Real load = rest * Real(0.5) * kmath::fabs(g_d) * (g_d < 0 ? R.Phi : L.Phi) * h;  // the other half
  const Real qL = g_d < 0 ? resting_support(L.Phi, L.p, 2 * load, rest, g_d, h) : L.p;
  const Real qR = g_d > 0 ? resting_support(R.Phi, R.p, 2 * load, rest, g_d, h) : R.p;
  const Real p_f = explicit_face_pressure(L.Phi, R.Phi, qL, qR, g_d, h, load);
  const Real w = R.un < L.un ? rest : Real(1);
  A = w * explicit_face_push_left(L.Phi, qL, p_f, g_d, h) + (1 - w) * A;
  B = w * explicit_face_push_right(R.Phi, qR, p_f, g_d, h) + (1 - w) * B;
}

// The skin merge's converse: how much of a dense cell B at rest under a resting skin (or vacuum) C
// lies above what B would hold if it carried just its half weight and C's weight, Phi_B -
// Phi_eos(carried) >= 0, weighted by the rest fades as the skin merge is. Mass crosses the step's
// explicit free-surface faces by advection alone, so a top row packed beyond its support has no
// other way to relax, and its push on the face is held by its (capped) yield viscosity: without the
// shed a bed settling from a uniform start packs its top row to several times its half weight and
// creeps for ever at a steady speed proportional to sqrt(T_floor). The explicit scheme's HLL
// diffusion at the free surface relaxes the same row to its support.
KOKKOS_INLINE_FUNCTION Real surface_shed_excess(const CellPrim& C, const CellPrim& B, Real g_d, Real h,
                                                const Material& mat) {
  const Real fades = dilute_fade(C.Phi, mat.Phi0) * dense_fade(B.Phi, mat.Phi0);
  if (g_d == 0 || !(fades > 0)) return 0;
  const Real g = kmath::fabs(g_d);
  const Real carried = skin_support(C, B, g, h);
  if (!(B.p > carried)) return 0;
  const Real excess = B.Phi - Phi_from_pressure(carried, B.T, phimax(B.c, mat.packing), mat.Phi0, mat.T0, B.Phi);
  if (!(excess > 0)) return 0;
  return stillness(C, B, g_d, h) * fades * skin_resting(C, B, g, h) * excess;
}

// The shed through a face from its left cell L to its right cell R along g_d (positive from L to R:
// against g, from the dense cell up into the skin), on the skin merge's time scale, the free-fall
// time of a cell (sqrt(|g_d| h) moves the excess in h / sqrt(|g_d| h)), at most max_speed (the caller's
// cap: a part of the excess per step).
KOKKOS_INLINE_FUNCTION Real face_surface_shed_flux(const CellPrim& L, const CellPrim& R, Real g_d, Real h,
                                                   const Material& mat, Real max_speed) {
  const Real speed = min2(kmath::sqrt(kmath::fabs(g_d) * h), max_speed);
  return g_d < 0 ? surface_shed_excess(R, L, g_d, h, mat) * speed : -surface_shed_excess(L, R, g_d, h, mat) * speed;
}

// The part of a dilute cell C's MUSCL face value its high face (along g) carries, resting on the cell
// B under it: a resting skin's content lies on its low face, so its high face sees only the top of
// its atmosphere, nothing for a cold skin (the explicit scheme's reconstruction, kernels/
// hydrostatic.hpp). With the shed filling the skin, the plain MUSCL value would carry the skin's creep
// up into the empty cell above, as dust that keeps falling back onto the bed.
KOKKOS_INLINE_FUNCTION Real skin_top_factor(const CellPrim& C, const CellPrim& B, Real g_d, Real h, Real Phi0) {
  return C.Phi < Phi0 ? layer_top_fraction(C, surface_cell_weights(C, B, g_d, h, Phi0), g_d, h) : Real(1);
}

// Normal acceleration of the momentum at the face: gravity on the face's material Phi_g less the
// pressure gradient. The pressure solve's faces take Phi_g = gravity_face_Phi (zero exactly in the
// discrete rest state), the others the two cells' mean (as the explicit scheme: never less).
KOKKOS_INLINE_FUNCTION Real face_acceleration(Real Phi_g, Real p_L, Real p_R, Real g_d, Real h) {
  return Phi_g * g_d - (p_R - p_L) / h;
}

// The share of a face's impulse dt a_f (per unit face volume) that goes to the momentum density of
// one of its two cells (volume fractions kappa, 1 for full cells): in proportion to their mass, so
// the impulse is conserved and a nearly empty cell next to a dense one (a free surface) takes the
// face's velocity change, not half the dense side's momentum (which gave the first dust above a
// resting bed speeds of metres per second). Two empty cells share by volume.
KOKKOS_INLINE_FUNCTION Real impulse_share(Real Phi_cell, Real kappa_cell, Real Phi_other, Real kappa_other) {
  const Real mass = kappa_cell * Phi_cell + kappa_other * Phi_other;
  if (mass > 0) return Phi_cell / mass;
  const Real vol = kappa_cell + kappa_other;
  return vol > 0 ? 1 / vol : Real(0);
}

// Mass flux by the face-mean normal velocity u_f and the upwind side's face Phi (MUSCL, limited:
// a cell loses at most 2 Phi dt |u_f| / h through the face), zero when u_f is. Nothing out of a
// vacuum cell (Phi <= Phi_vacuum): it holds no material in the model's sense (u = T = 0), and the
// trace of mass it holds would leave with a c that is not its own (the segregation substeps read a
// vacuum cell's c as 0; a pure small phase lost phi = Phi by 3e-17 in a cell of dust).
KOKKOS_INLINE_FUNCTION Real upwind_mass_flux(Real Phi_L, Real Phi_R, Real face_L, Real face_R, Real u_f,
                                             Real Phi_vacuum) {
  const bool from_left = u_f >= 0;
  return (from_left ? Phi_L : Phi_R) > Phi_vacuum ? u_f * (from_left ? face_L : face_R) : Real(0);
}

}  // namespace gf
