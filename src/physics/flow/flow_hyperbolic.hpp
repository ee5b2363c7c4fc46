#pragma once
// The explicit part of the flow: primitives from the conserved state, then the well-balanced
// HLLC face fluxes (advection, pressure, gravity through the hydrostatic correction) and, with
// segregation compiled in, the exact Godunov segregation flux of phi.
#include "kernels/hydrostatic.hpp"
#include "kernels/segregation.hpp"
#include "physics/flow/flow_layout.hpp"
#include "physics/flow/flow_setup.hpp"
#include "physics/flux_divergence.hpp"

namespace gf::flow {

// W = primitives of U on every cell (ghosts included).
template <bool kSeg>
void compute_primitives(const Grid& grid, const Material& mat, Real Phi_vacuum, const Array4& U, const Array4& W) {
  par_for("flow_primitives", grid.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = U(kPhi, k, j, i);
    const bool filled = Phi > Phi_vacuum;
    const Real inv = filled ? 1 / Phi : Real(0);
    const Real ux = U(kMx, k, j, i) * inv, uy = U(kMy, k, j, i) * inv;
    const Real T = max2(U(kPT, k, j, i) * inv, Real(0));
    Real c = Real(0);
    // c = phi/Phi in vacuum too (not 0): HLL's diffusion draws mass out of a vacuum cell, and a c of 0
    // kept its phi behind, which the vacuum clamp then discarded, up to Phi_vacuum per cell (5e-9 of
    // the small mass of the 4x64 remixing column at Phi_vacuum = 1e-6; now 3e-15).
    if constexpr (kSeg) c = small_fraction(U(kSmall, k, j, i), Phi, Real(0));
    const Real G = compress_G(Phi, phimax(c, mat.packing));
    W(wPhi, k, j, i) = Phi;
    W(wUx, k, j, i) = ux;
    W(wUy, k, j, i) = uy;
    W(wT, k, j, i) = T;
    W(wC, k, j, i) = c;
    W(wP, k, j, i) = pressure(Phi, T, G, mat);
  });
}

template <bool kSeg>
struct FlowFaceFlux {
  static constexpr int NV = num_conserved<kSeg>();
  static constexpr int kDim = 2;
  Array4 W;
  Grid grid;
  Material mat;
  Limiter lim;
  Real g[2];
  Real Phi_vacuum, S0;
  // The shear-rate law: q_n = S gamma_dot_f (g_hat . n) from the cells' shear rates of the step's start.
  bool shear_law = false;
  Real S_shear = 0, g_hat[2] = {0, 0};
  Array4 gamma;  // flow/shear_rate.hpp; empty under the temperature law
  bool wall_lo[2], wall_hi[2];
  bool eb = false;
  Array3 kappa;  // with eb: covered cells (kappa = 0) take no part in reconstruction stencils

  KOKKOS_INLINE_FUNCTION CellPrim prim(int d, int k, int j, int i) const {
    const int n = d == 0 ? wUx : wUy, t = d == 0 ? wUy : wUx;
    return {W(wPhi, k, j, i), W(n, k, j, i), W(t, k, j, i), W(wT, k, j, i), W(wC, k, j, i), W(wP, k, j, i)};
  }

  // The flux through the low face of cell (k, j, i) in direction d with the hydrostatic corrections
  // of its normal momentum as the cells on its left and right see them (flux_divergence.hpp).
  KOKKOS_INLINE_FUNCTION SidedFlux<NV> operator()(int d, int k, int j, int i) const {
    SidedFlux<NV> out;
    out.f = riemann_flux(d, k, j, i, out.corr_left, out.corr_right);
    return out;
  }
  KOKKOS_INLINE_FUNCTION static int corrected_component(int d) { return kMx + d; }

  // The Riemann flux through the low face of (k, j, i) in direction d, and the hydrostatic
  // corrections of its normal momentum as the cells on its left and right see them.
  KOKKOS_INLINE_FUNCTION FluxVec<NV> riemann_flux(int d, int k, int j, int i, Real& corr_left, Real& corr_right) const {
    const Real h = d == 0 ? grid.dx : grid.dy;
    const Real gd = g[d];
    int km = k, jm = j, im = i, kmm = k, jmm = j, imm = i, kp = k, jp = j, ip = i;
    step_along(d, -1, km, jm, im);
    step_along(d, -2, kmm, jmm, imm);
    step_along(d, 1, kp, jp, ip);
    CellPrim Lm = prim(d, kmm, jmm, imm), L = prim(d, km, jm, im), R = prim(d, k, j, i), Rp = prim(d, kp, jp, ip);
    if (eb) {  // a covered outer stencil cell: one-sided, so the limited slope there is zero
      if (kappa(kmm, jmm, imm) <= 0) Lm = L;
      if (kappa(kp, jp, ip) <= 0) Rp = R;
    }
    const SideRecon sl = reconstruct_side(Lm, L, R, Real(1), gd, h, lim, mat);
    const SideRecon sr = reconstruct_side(L, R, Rp, Real(-1), gd, h, lim, mat);
    const int face = d == 0 ? i - grid.ng : j - grid.ng;
    const int n = d == 0 ? grid.nx : grid.ny;
    FlowFlux f;
    if (face == 0 && wall_lo[d]) f = wall_flux(sr.face, Phi_vacuum, false);
    else if (face == n && wall_hi[d]) f = wall_flux(sl.face, Phi_vacuum, true);
    else {
      f = hllc_flux(sl.face, sr.face, Phi_vacuum);
      // A resting skin falls into the dense cell under it where that cell has room (hydrostatic.hpp).
      const Real merge = face_skin_merge_flux(L, R, gd, h, mat, Phi_vacuum);
      if (merge != 0) {
        const CellPrim& skin = gd < 0 ? R : L;
        f.mass += merge;
        f.mom_n += merge * skin.un;
        f.mom_t += merge * skin.ut;
        f.heat += merge * skin.T;
        f.small += merge * skin.c;
      }
    }
    FluxVec<NV> out;
    corr_left = sl.correction;
    corr_right = sr.correction;
    out.v[kPhi] = f.mass;
    out.v[kMx + d] = f.mom_n;
    out.v[kMx + (1 - d)] = f.mom_t;
    out.v[kPT] = f.heat;
    if constexpr (kSeg) {
      // Segregation acts only between filled faces; walls carry no flux of phi.
      const Real Phi_f = min2(sl.face.Phi, sr.face.Phi);
      const Real q_n = shear_law ? shear_rate_q_n(S_shear, min2(gamma(0, km, jm, im), gamma(0, k, j, i)), g_hat[d])
                                 : segregation_q_n(S0, min2(sl.face.T, sr.face.T), gd);
      const bool wall = (face == 0 && wall_lo[d]) || (face == n && wall_hi[d]);
      out.v[kSmall] = wall ? Real(0) : segregation_face_flux(f.mass, sl.face.c, sr.face.c, Phi_f, q_n);
    }
    return out;
  }
};

}  // namespace gf::flow
