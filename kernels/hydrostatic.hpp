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
// The momentum flux seen by cell C is the Riemann flux plus a correction -s g_d Phi_C h/2, which is
// where gravity enters: the corrections sum to exactly Phi_C g_d h, and at equilibrium they cancel
// the pressure difference to round-off (Audusse et al. 2004, generalised). Unclamped it equals
// p_C + s sigma/2 - p_face.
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

// Fades over 1% of Phi0 on either side of it, so no treatment switches on as a cell crosses Phi0
// (a settling bed's and a drum's surface cells cross it; a switch turned round-off differences
// between columns of an x-uniform bed into finite ones).
KOKKOS_INLINE_FUNCTION Real dense_fade(Real Phi, Real Phi0) {
  return clamp((Phi - Phi0) / (Real(0.01) * Phi0), Real(0), Real(1));
}
KOKKOS_INLINE_FUNCTION Real dilute_fade(Real Phi, Real Phi0) {
  return clamp((Phi0 - Phi) / (Real(0.01) * Phi0), Real(0), Real(1));
}

// How still a cell C and the cell B it lies on are, in [0, 1]: 1 at rest, 0 from 1% of the free-fall
// speed of a cell, sqrt(|g_d| h), on. The rest treatments of a settling bed (a top row's support,
// the skin merge) act only there: on a drum's surface, which turns at ~8 mm/s, they would lock the
// flowing layer into avalanches instead of a steady flow.
KOKKOS_INLINE_FUNCTION Real stillness(const CellPrim& C, const CellPrim& B, Real g_d, Real h) {
  const Real u_still = Real(0.01) * kmath::sqrt(kmath::fabs(g_d) * h);
  const Real speed = max2(kmath::sqrt(C.un * C.un + C.ut * C.ut), kmath::sqrt(B.un * B.un + B.ut * B.ut));
  return u_still > 0 ? clamp(1 - speed / u_still, Real(0), Real(1)) : Real(0);
}

// How much a dilute cell C (Phi < Phi0) is a partly filled surface cell resting on the cell B below it
// (along g), in [0, 1]: its content is then a layer lying on its low face, which carries its whole
// weight, and its high face carries none. Continuous in B's state and in C's speed (a free surface
// of cells that switch treatments makes a flowing drum sensitive: tests/test_solver_guess.cpp):
//  - B carries it as far as B's own pressure holds B's half weight, p_B / (|g_d| Phi_B h / 2): a
//    settled bed's top row (p_B >= that) fully, a cold dilute cell not at all; a dense B at rest
//    fully, whatever its p (it rests itself then, resting_pressure);
//  - only a cell nearly at rest on B is a resting layer: it fades out over normal speeds relative to
//    B up to 0.1 sqrt(|g_d| h), so a dilute cell falling onto a bed (impact) keeps the dilute
//    treatment; for the layer's top (which a resting or falling layer does not reach) only motion
//    against g counts.
struct SurfaceCellWeights {
  Real support;  // of its weight (low face)
  Real top;      // of its layer's top (high face): the speed fade counts only rising motion
};

KOKKOS_INLINE_FUNCTION SurfaceCellWeights surface_cell_weights(const CellPrim& C, const CellPrim& B, Real g_d, Real h,
                                                                Real Phi0) {
  const Real half_weight_B = Real(0.5) * kmath::fabs(g_d) * B.Phi * h;
  if (g_d == 0 || !(half_weight_B > 0)) return {Real(0), Real(0)};
  const Real bed_below =
      max2(stillness(C, B, g_d, h) * dense_fade(B.Phi, Phi0), clamp(B.p / half_weight_B, Real(0), Real(1)));
  const Real u_ref = Real(0.1) * kmath::sqrt(kmath::fabs(g_d) * h);
  const Real du = C.un - B.un;  // relative to the cell it rests on (a drum's bed turns)
  const Real rising = max2(g_d < 0 ? du : -du, Real(0));
  return {bed_below * clamp(1 - kmath::fabs(du) / u_ref, Real(0), Real(1)),
          bed_below * clamp(1 - rising / u_ref, Real(0), Real(1))};
}

// Effective cell-centre pressure of such a cell resting on B: at least half its weight per unit
// face, max(p, |g_d| Phi h / 2), in the proportion surface_cell_weights. A dense cell C continues it
// and adds the weight of a resting skin A above it (A null: not known), so that a top row whose Phi
// lies between Phi0 and the packing that carries its half weight, which has no other discrete rest
// state, rests as a partly filled cell does.
// A settled bed's top row holds p >= its half weight and the skin's, where this is p.
KOKKOS_INLINE_FUNCTION Real resting_pressure(const CellPrim& C, const CellPrim& B, const CellPrim* A, Real g_d, Real h,
                                             const Material& mat) {
  const Real half_weight = Real(0.5) * kmath::fabs(g_d) * C.Phi * h;
  const Real still = g_d != 0 ? stillness(C, B, g_d, h) : Real(0);
  Real load = 0;
  if (A && still > 0)
    load = dense_fade(C.Phi, mat.Phi0) * dilute_fade(A->Phi, mat.Phi0) * kmath::fabs(g_d) * A->Phi * h *
           surface_cell_weights(*A, C, g_d, h, mat.Phi0).support;
  const Real own = max2(half_weight - C.p, Real(0));
  const Real with_load = max2(half_weight + load - C.p, Real(0));
  if (!(with_load > 0)) return C.p;
  // Moving, a dense cell keeps the support only within 1% of Phi0 (no jump as it crosses Phi0).
  const Real band = clamp(1 - (C.Phi - mat.Phi0) / (Real(0.01) * mat.Phi0), Real(0), Real(1));
  const Real support = max2(band, still) * own + still * (with_load - own);
  return C.p + surface_cell_weights(C, B, g_d, h, mat.Phi0).support * support;
}

// A dilute layer in a cell of height h under gravity g_d is an isothermal atmosphere of scale height
// H = p / (Phi |g_d|): Phi(z) ~ exp(-z / H). Its top (z = h) holds the fraction x / (e^x - 1) of the
// cell's mean, x = h / H: 1 for a hot layer (H >> h), exponentially small for a cold one, 0 at p = 0.
KOKKOS_INLINE_FUNCTION Real atmosphere_top_fraction(const CellPrim& C, Real g_d, Real h) {
  if (!(C.p > 0)) return 0;
  const Real x = kmath::fabs(g_d) * C.Phi * h / C.p;
  if (x < Real(1e-8)) return 1;
  return x < Real(700) ? x / kmath::expm1(x) : Real(0);
}

// The part of a partly filled surface cell C's Phi its high face (along g) reaches, with its weights
// w (surface_cell_weights): the top of its atmosphere as far as it is a resting layer, all of it
// otherwise.
KOKKOS_INLINE_FUNCTION Real layer_top_fraction(const CellPrim& C, const SurfaceCellWeights& w, Real g_d, Real h) {
  return w.top > 0 ? 1 - w.top * (1 - atmosphere_top_fraction(C, g_d, h)) : Real(1);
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
  if (C.Phi >= mat.Phi0) {
    // Dense (yield-supported) cell: hydrostatic reconstruction of the pressure. A dilute neighbour
    // above C rests on C: its pressure is its effective one (resting_pressure).
    // C's own is its effective pressure too (on the cell below it; none without gravity along d).
    const Real pM = g_d > 0 ? resting_pressure(M, C, nullptr, g_d, h, mat) : M.p;
    const Real pP = g_d < 0 ? resting_pressure(P, C, nullptr, g_d, h, mat) : P.p;
    const Real pC = g_d != 0 ? resting_pressure(C, g_d < 0 ? M : P, g_d < 0 ? &P : &M, g_d, h, mat) : C.p;
    const Real dm = pC - pM - g_d * h * Real(0.5) * (M.Phi + C.Phi);
    const Real dp = pP - pC - g_d * h * Real(0.5) * (C.Phi + P.Phi);
    const Real sigma = limited_slope(dm, dp, lim);
    // Clamped at 0 for the Riemann problem; the correction still applies the whole weight (a
    // clamp-consistent correction would take the weight above p_C from a top row with p_C < w/2: a
    // false equilibrium under a skin the row cannot carry).
    f.p = max2(pC + half * (g_d * C.Phi * h + sigma), Real(0));
    r.correction = -half * g_d * C.Phi * h;
    // Where the pressure says nothing about Phi (T = 0 and p = 0 at a free surface) the limited
    // linear Phi, capped at Phi0, is used.
    f.Phi = Phi_from_pressure(f.p, f.T, Pm, mat.Phi0, mat.T0, Phi_lin);
  } else {
    // Dilute cell: its pressure scale height can be far below h (T -> 0 makes it pressureless), so a
    // hydrostatic extrapolation would invent dense face states. Plain MUSCL of Phi, the face pressure
    // from the EOS, and the whole weight Phi_C g_d h as the explicit source (split over the faces).
    // As a partly filled surface cell (weight sw, surface_cell_weights) its face pressures are its
    // effective pressure -+ half its weight: a resting skin in the discrete balance
    // p_bed - w_bed / 2 = w_skin is an equilibrium with zero mass flux (HLLC at equal pressure and
    // rest). Without it the skin's weight has no support (EOS pressure 0 at T = 0): no discrete
    // equilibrium exists for a bed whose mass is not a whole number of equilibrium rows, and the skin
    // circulates for ever. Its high face sees the top of the layer's atmosphere
    // (atmosphere_top_fraction): a cold skin reaches it with nothing, so HLL moves no mass into the
    // empty cell above (the MUSCL value there would feed a dust that falls back onto the bed).
    const SurfaceCellWeights w = surface_cell_weights(C, g_d < 0 ? M : P, g_d, h, mat.Phi0);
    const Real sw = w.support;
    const bool high_face = s * g_d < 0;
    const Real top = high_face ? layer_top_fraction(C, w, g_d, h) : Real(1);
    f.Phi = top * clamp(Phi_lin, Real(0), Real(0.999) * Pm);
    const Real p_eos = pressure(f.Phi, f.T, compress_G(f.Phi, Pm), mat);
    const Real p_rest = max2(C.p, Real(0.5) * kmath::fabs(g_d) * C.Phi * h);
    f.p = sw * max2(p_rest + half * g_d * C.Phi * h, Real(0)) + (1 - sw) * p_eos;
    r.correction = -half * g_d * C.Phi * h;
  }
  f.cs = safe_sqrt(sound_speed2(f.Phi, f.T, f.c, mat));
  return r;
}

// What a dense cell B must carry per unit face under a skin C lying on it (g = |g_d|): its own half
// weight and C's whole weight. The skin merge fills B up to it, the implicit step's shed
// (kernels/allspeed.hpp) empties B down to it.
KOKKOS_INLINE_FUNCTION Real skin_support(const CellPrim& C, const CellPrim& B, Real g, Real h) {
  return Real(0.5) * g * B.Phi * h + g * C.Phi * h;
}

// How much a skin C lies on B in their normal speeds (g = |g_d|): 1 moving together, 0 from
// 0.1 sqrt(g h) apart (a skin falling onto the row, or torn off it).
KOKKOS_INLINE_FUNCTION Real skin_resting(const CellPrim& C, const CellPrim& B, Real g, Real h) {
  const Real u_ref = Real(0.1) * kmath::sqrt(g * h);
  return clamp(1 - kmath::fabs(C.un - B.un) / u_ref, Real(0), Real(1));
}

// Mass a resting skin C (Phi_C < Phi0) passes into the dense cell B it lies on, per unit face and
// time, where B has room: B cannot yet carry its own half weight and C's weight. The skin's content
// lies on its low face, so it falls into B on the free-fall time of a cell, sqrt(h / |g_d|) (at
// most half of B's sound speed, so a step moves at most cfl / 2 of C's content). B's room fades as
// B fills: the flux stops where B carries the skin (a settled bed's top row under a resting skin).
// The skin keeps twice the vacuum threshold: as a vacuum cell it would take HLL's diffusion from
// the dense face below it (a burst of 4.5e-3 out of the top row on 4x12).
KOKKOS_INLINE_FUNCTION Real skin_merge_flux(const CellPrim& C, const CellPrim& B, Real g_d, Real h, const Material& mat,
                                            Real Phi_vacuum) {
  const Real content = C.Phi - 2 * Phi_vacuum;
  const Real fades = dilute_fade(C.Phi, mat.Phi0) * dense_fade(B.Phi, mat.Phi0);
  if (g_d == 0 || !(fades > 0) || !(content > 0)) return 0;
  const Real g = kmath::fabs(g_d);
  const Real carries = skin_support(C, B, g, h);
  const Real room = clamp(1 - B.p / carries, Real(0), Real(1));
  if (!(room > 0)) return 0;
  const Real resting = skin_resting(C, B, g, h);
  const Real speed = min2(kmath::sqrt(g * h), Real(0.5) * safe_sqrt(sound_speed2(B.Phi, B.T, B.c, mat)));
  return stillness(C, B, g_d, h) * fades * room * resting * content * speed;
}

// The skin merge through a face from its left cell L to its right cell R along g_d (positive from L
// to R): the upper cell along g is the skin, the lower one the cell it falls into.
KOKKOS_INLINE_FUNCTION Real face_skin_merge_flux(const CellPrim& L, const CellPrim& R, Real g_d, Real h,
                                                 const Material& mat, Real Phi_vacuum) {
  return g_d < 0 ? -skin_merge_flux(R, L, g_d, h, mat, Phi_vacuum) : skin_merge_flux(L, R, g_d, h, mat, Phi_vacuum);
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
