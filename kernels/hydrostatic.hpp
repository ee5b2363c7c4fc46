#pragma once
// Well-balanced (hydrostatic) reconstruction of one cell's state at one of its faces.
//
// The pressure is reconstructed as the cell's own hydrostatic profile plus a limited perturbation:
//   p_face = p_C + s (g_d Phi_C h/2 + sigma/2),   s = +1 (high face) or -1 (low face)
// where sigma limits the perturbation differences
//   delta_- = p_C - p_M - g_d h (Phi_M + Phi_C)/2,   delta_+ = p_P - p_C - g_d h (Phi_C + Phi_P)/2,
// which vanish exactly in the discrete lithostatic equilibrium p_P - p_C = g_d h (Phi_C + Phi_P)/2.
// The face volume fraction follows from the inverse EOS at the face's T and c, so at equilibrium both
// sides of a face carry the same pressure and zero velocity and the (HLLC) flux is pure pressure.
// The momentum flux seen by cell C is the Riemann flux plus a correction (p_C + s sigma/2 - p_face),
// which is where gravity enters: without clamping the corrections sum to exactly Phi_C g_d h, and at
// equilibrium they cancel the pressure difference to round-off (Audusse et al. 2004, generalised).
#include "kernels/closures.hpp"
#include "kernels/eos_inverse.hpp"
#include "kernels/reconstruct.hpp"
#include "kernels/riemann.hpp"

namespace gf {

// Primitive state of one cell, in the face-normal frame of the direction being swept.
struct CellPrim {
  Real Phi, un, ut, T, c, p;
};

struct SideRecon {
  FaceState face;     // state of cell C at the face
  Real correction;    // added to the normal-momentum flux seen by cell C
};

// Effective cell-centre pressure of a dilute cell (Phi < Phi0) resting on a dense one: at least half
// its weight per unit face, max(p, |g_d| Phi h / 2), so that its low face (along g) carries its whole
// weight and its high face none. A dense cell keeps its EOS pressure.
// Only a cell nearly at rest is a resting layer: the weight resting_weight fades it out over normal
// speeds up to 0.1 sqrt(|g_d| h), so a dilute cell falling onto a bed (impact) keeps the dilute treatment.
KOKKOS_INLINE_FUNCTION Real resting_weight(const CellPrim& C, Real g_d, Real h) {
  const Real u_ref = Real(0.1) * kmath::sqrt(kmath::fabs(g_d) * h);
  return clamp(1 - kmath::fabs(C.un) / u_ref, Real(0), Real(1));
}

KOKKOS_INLINE_FUNCTION Real resting_pressure(const CellPrim& C, Real g_d, Real h, const Material& mat) {
  if (C.Phi >= mat.Phi0) return C.p;
  const Real theta = resting_weight(C, g_d, h);
  return theta * max2(C.p, Real(0.5) * kmath::fabs(g_d) * C.Phi * h) + (1 - theta) * C.p;
}

KOKKOS_INLINE_FUNCTION SideRecon reconstruct_side(const CellPrim& M, const CellPrim& C, const CellPrim& P, Real s,
                                                  Real g_d, Real h, Limiter lim, Material mat) {
  const Real half = Real(0.5) * s;
  SideRecon r;
  FaceState& f = r.face;
  f.un = C.un + half * limited_slope(C.un - M.un, P.un - C.un, lim);
  f.ut = C.ut + half * limited_slope(C.ut - M.ut, P.ut - C.ut, lim);
  f.T = max2(C.T + half * limited_slope(C.T - M.T, P.T - C.T, lim), Real(0));
  f.c = clamp(C.c + half * limited_slope(C.c - M.c, P.c - C.c, lim), Real(0), Real(1));
  const Real Phi_lin = C.Phi + half * limited_slope(C.Phi - M.Phi, P.Phi - C.Phi, lim);
  const Real Pm = phimax(f.c, mat.packing);
  // The neighbour below C along g (M for g_d < 0, P for g_d > 0); none without gravity along d.
  const bool dense_below = g_d != 0 && (g_d < 0 ? M.Phi : P.Phi) >= mat.Phi0;
  if (C.Phi >= mat.Phi0) {
    // Dense (yield-supported) cell: hydrostatic reconstruction of the pressure. A dilute neighbour
    // above C rests on C: its pressure is its effective one (resting_pressure).
    const Real pM = g_d > 0 ? resting_pressure(M, g_d, h, mat) : M.p;
    const Real pP = g_d < 0 ? resting_pressure(P, g_d, h, mat) : P.p;
    const Real dm = C.p - pM - g_d * h * Real(0.5) * (M.Phi + C.Phi);
    const Real dp = pP - C.p - g_d * h * Real(0.5) * (C.Phi + P.Phi);
    const Real sigma = limited_slope(dm, dp, lim);
    f.p = max2(C.p + half * (g_d * C.Phi * h + sigma), Real(0));
    r.correction = C.p + half * sigma - f.p;
    // Where the pressure says nothing about Phi (T = 0 and p = 0 at a free surface) the limited
    // linear Phi, capped at Phi0, is used.
    f.Phi = Phi_from_pressure(f.p, f.T, Pm, mat.Phi0, mat.T0, Phi_lin);
  } else if (dense_below) {
    // Dilute cell resting on a dense one: a partly filled cell at the free surface. Its content is a
    // layer lying on the face below, which carries its whole weight; the face above carries none
    // (resting_pressure). Face pressures are its effective pressure -+ half its weight, so a resting
    // skin above a bed in the discrete balance p_bed - w = p_face of the skin is an equilibrium with
    // zero mass flux (HLLC at equal pressure and rest). The corrections are the same weight split as
    // below; only the face pressures differ from the EOS. Without it the skin's weight has no
    // support (EOS pressure 0 at T = 0 below Phi0): no discrete equilibrium exists for a bed whose mass
    // is not a whole number of equilibrium rows, and the skin circulates for ever (issue 17).
    const Real pt = resting_pressure(C, g_d, h, mat);
    f.Phi = clamp(Phi_lin, Real(0), Real(0.999) * Pm);
    const Real p_eos = pressure(f.Phi, f.T, compress_G(f.Phi, Pm), mat);
    const Real theta = resting_weight(C, g_d, h);
    f.p = theta * max2(pt + half * g_d * C.Phi * h, Real(0)) + (1 - theta) * p_eos;
    r.correction = -half * g_d * C.Phi * h;
  } else {
    // Dilute cell: its pressure scale height can be far below h (T -> 0 makes it pressureless), so a
    // hydrostatic extrapolation would invent dense face states. Plain MUSCL of Phi, the face pressure
    // from the EOS, and the whole weight Phi_C g_d h as the explicit source (split over the faces).
    f.Phi = clamp(Phi_lin, Real(0), Real(0.999) * Pm);
    f.p = pressure(f.Phi, f.T, compress_G(f.Phi, Pm), mat);
    r.correction = -half * g_d * C.Phi * h;
  }
  f.cs = safe_sqrt(sound_speed2(f.Phi, f.T, f.c, mat));
  return r;
}

// A plane wall: the outside state is the mirror image of the inside face state; no mass, heat or
// small particles cross it, the normal momentum flux is the wall pressure of that Riemann problem.
KOKKOS_INLINE_FUNCTION FlowFlux wall_flux(const FaceState& inside, Real Phi_vacuum, bool wall_on_high_side) {
  FaceState mirror = inside;
  mirror.un = -inside.un;
  const FlowFlux f = wall_on_high_side ? hllc_flux(inside, mirror, Phi_vacuum) : hllc_flux(mirror, inside, Phi_vacuum);
  return {Real(0), f.mom_n, Real(0), Real(0), Real(0)};
}

}  // namespace gf
