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
  if (C.Phi >= mat.Phi0) {
    // Dense (yield-supported) cell: hydrostatic reconstruction of the pressure.
    const Real dm = C.p - M.p - g_d * h * Real(0.5) * (M.Phi + C.Phi);
    const Real dp = P.p - C.p - g_d * h * Real(0.5) * (C.Phi + P.Phi);
    const Real sigma = limited_slope(dm, dp, lim);
    f.p = max2(C.p + half * (g_d * C.Phi * h + sigma), Real(0));
    r.correction = C.p + half * sigma - f.p;
    // Where the pressure says nothing about Phi (T = 0 and p = 0 at a free surface) the limited
    // linear Phi, capped at Phi0, is used.
    f.Phi = Phi_from_pressure(f.p, f.T, Pm, mat.Phi0, mat.T0, Phi_lin);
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
