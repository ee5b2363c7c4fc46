#pragma once
// Approximate Riemann solvers for the granular Euler part in a face-normal frame:
//   U = (Phi, Phi u_n, Phi u_t, Phi T, phi),  F = (Phi u_n, Phi u_n^2 + p, Phi u_n u_t, Phi u_n T, Phi u_n c)
// HLLC resolves the contact: a bed at rest with continuous p but jumps in Phi (segregated packing,
// different T) gives zero mass flux exactly, which the well-balanced scheme needs. Near vacuum HLL,
// whose intermediate state is a positive average, is used instead. u_t, T and c are passive: their
// fluxes are the mass flux times the upwind side's value, which keeps T >= 0 and 0 <= c <= 1.
#include "kernels/math.hpp"

namespace gf {

struct FaceState {
  Real Phi, un, ut, T, c, p, cs;  // cs: sound speed sqrt(dp/dPhi) at fixed T, c
};

struct FlowFlux {
  Real mass, mom_n, mom_t, heat, small;  // heat: flux of Phi T; small: flux of phi
};

KOKKOS_INLINE_FUNCTION FlowFlux passive_flux(Real mass, Real mom_n, const FaceState& up) {
  return {mass, mom_n, mass * up.ut, mass * up.T, mass * up.c};
}

// Davis wave-speed estimates (bounds of both sides' characteristic speeds).
KOKKOS_INLINE_FUNCTION void wave_speeds(const FaceState& L, const FaceState& R, Real& SL, Real& SR) {
  SL = min2(L.un - L.cs, R.un - R.cs);
  SR = max2(L.un + L.cs, R.un + R.cs);
}

KOKKOS_INLINE_FUNCTION FlowFlux hll_flux(const FaceState& L, const FaceState& R) {
  Real SL, SR;
  wave_speeds(L, R, SL, SR);
  const Real mL = L.Phi * L.un, mR = R.Phi * R.un;
  const Real fL = mL * L.un + L.p, fR = mR * R.un + R.p;
  Real mass, mom;
  if (SL >= 0) {
    mass = mL;
    mom = fL;
  } else if (SR <= 0) {
    mass = mR;
    mom = fR;
  } else {
    const Real inv = 1 / (SR - SL);
    mass = (SR * mL - SL * mR + SL * SR * (R.Phi - L.Phi)) * inv;
    mom = (SR * fL - SL * fR + SL * SR * (mR - mL)) * inv;
  }
  return passive_flux(mass, mom, mass >= 0 ? L : R);
}

KOKKOS_INLINE_FUNCTION FlowFlux hllc_flux(const FaceState& L, const FaceState& R, Real Phi_vacuum) {
  if (L.Phi < Phi_vacuum || R.Phi < Phi_vacuum) return hll_flux(L, R);
  Real SL, SR;
  wave_speeds(L, R, SL, SR);
  const Real mL = L.Phi * L.un, mR = R.Phi * R.un;
  if (SL >= 0) return passive_flux(mL, mL * L.un + L.p, L);
  if (SR <= 0) return passive_flux(mR, mR * R.un + R.p, R);
  const Real aL = L.Phi * (SL - L.un), aR = R.Phi * (SR - R.un);  // aL <= 0 <= aR
  const Real den = aL - aR;
  if (!(den < 0)) return hll_flux(L, R);
  const Real Ss = clamp((R.p - L.p + L.un * aL - R.un * aR) / den, SL, SR);
  if (Ss >= 0) {
    // PhiS - Phi_L written so that a face at rest (Ss = u_n = 0) gives exactly zero mass flux.
    const Real PhiS = aL / (SL - Ss);  // star-state volume fraction, >= 0
    const Real mass = mL + SL * L.Phi * (Ss - L.un) / (SL - Ss);
    const Real mom = mL * L.un + L.p + SL * (PhiS * Ss - mL);
    return passive_flux(mass, mom, L);
  }
  const Real PhiS = aR / (SR - Ss);
  const Real mass = mR + SR * R.Phi * (Ss - R.un) / (SR - Ss);
  const Real mom = mR * R.un + R.p + SR * (PhiS * Ss - mR);
  return passive_flux(mass, mom, R);
}

}  // namespace gf
