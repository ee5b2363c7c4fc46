#include "physics/flow/flow_allspeed.hpp"

#include "core/errors.hpp"
#include "kernels/closures.hpp"
#include "kernels/reconstruct.hpp"
#include "kernels/segregation.hpp"
#include "physics/flow/allspeed_faces.hpp"

namespace gf {

using namespace flow;
using allspeed::FaceSet;
using allspeed::Faces;
using allspeed::face_box;
using allspeed::face_prim;
using allspeed::face_stencil;
using allspeed::FaceStencil;
using allspeed::plane_faces;

template <bool kSeg>
FlowAllSpeedStep<kSeg>::FlowAllSpeedStep(const FlowSetup& setup, const EBGeometry& eb) : setup_(setup), eb_(eb) {
  const Grid& g = setup.grid;
  if (g.nz > 1) throw InputError("flow.pressure = \"implicit\": 2D grids only");
  for (int d = 0; d < 2; ++d)
    if (setup.bc.lo[d] == BoundaryKind::Outflow || setup.bc.hi[d] == BoundaryKind::Outflow)
      throw InputError("flow.pressure = \"implicit\" does not support outflow boundaries yet");
  const int nk = g.nk(), nj = g.nj(), ni = g.ni();
  P_ = Array4("allspeed_p", 2, nk, nj, ni);
  Ax_ = Array3("allspeed_ax", nk, nj, ni);
  Ay_ = Array3("allspeed_ay", nk, nj, ni);
  Bx_ = Array3("allspeed_bx", nk, nj, ni);
  By_ = Array3("allspeed_by", nk, nj, ni);
  if (kSeg) {
    Qx_ = Array3("allspeed_qx", nk, nj, ni);
    Qy_ = Array3("allspeed_qy", nk, nj, ni);
    keep_ = Array4("allspeed_segregation_keep", 2, nk, nj, ni);
  }
  Mx_ = Array3("allspeed_mx", nk, nj, ni);
  My_ = Array3("allspeed_my", nk, nj, ni);
  Ex_ = Array3("allspeed_ex", nk, nj, ni);
  Ey_ = Array3("allspeed_ey", nk, nj, ni);
  Gx_ = Array4("allspeed_gx", 5, nk, nj, ni);
  Gy_ = Array4("allspeed_gy", 5, nk, nj, ni);
  b_ = Array3("allspeed_b", nk, nj, ni);
  r_ = Array3("allspeed_r", nk, nj, ni);
  a_ = Array3("allspeed_a", nk, nj, ni);
  dp_ = Array3("allspeed_dp", nk, nj, ni);
  local_ = IArray3("allspeed_local", nk, nj, ni);
  x_ = Array3("allspeed_x", nk, nj, ni);
  rhs_ = Array3("allspeed_newton_rhs", nk, nj, ni);
  op_ = CellOperator::zeros(g, setup.bc.lo[0] == BoundaryKind::Periodic, setup.bc.lo[1] == BoundaryKind::Periodic);
}

template <bool kSeg>
Real FlowAllSpeedStep<kSeg>::stable_dt(const Array4& W, StepLimit& limit) const {
  classify_faces(W, W, wP, 0);  // every face explicit: gravity on the mean, never less
  face_accelerations(W, W, wP);
  const Grid g = setup_.grid;
  const Real cfl = setup_.cfl, vac = setup_.Phi_vacuum;
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], Phi0 = setup_.material.Phi0;
  const Material mat = setup_.material;
  const Array3 Ax = Ax_, Ay = Ay_, Bx = Bx_, By = By_, Mx = Mx_, My = My_;
  const Faces pf = plane_faces(setup_, eb_);
  // A turning drum's wall sets its cut cells moving at its own speed within one step (the viscous
  // solve is implicit), and the step's mass flux carries them with it: the wall's speed counts as
  // theirs. At rest at t = 0, a drum at 10 rev/s took 2e-2 s steps (0.06 m of wall travel, 10 cells)
  // and emptied a cut cell.
  const Real wall_speed = setup_.drum ? kmath::fabs(setup_.omega) * setup_.drum_wall.R : Real(0);
  RateLoc::value_type rate;
  par_reduce("allspeed_stable_dt", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i,
                                                               RateLoc::value_type& r) {
    const Real Phi = W(wPhi, k, j, i);
    if (!(Phi > vac)) return;
    if (pf.volume(k, j, i) < Real(0.5)) return;  // small cut cells: state redistribution of the update
    const Real T = W(wT, k, j, i);
    // The kinetic part of the sound speed, G sqrt(T): the step lags T in the pressure solve, and T
    // feeds back on the pressure through G (up to 1e12 near packing): taken explicitly it must be
    // resolved (a bed pressed under 100 g heated to T ~ 1e3 m^2/s^2 within five steps of 230x the
    // acoustic CFL). A cold bed's sound (the yield part) stays implicit.
    const Real ck = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing)) * safe_sqrt(T);
    // The speed the cell reaches within the step: |u| + dt |A| / Phi. Solve dt (s + dt a) = cfl.
    const Real uw = pf.volume(k, j, i) < 1 ? wall_speed : Real(0);
    const Real ux = kmath::fabs(W(wUx, k, j, i)), uy = kmath::fabs(W(wUy, k, j, i));
    const Real hx = g.nx > 1 ? 1 / g.dx : Real(0), hy = g.ny > 1 ? 1 / g.dy : Real(0);
    const Real s_flow = max2(ux, uw) * hx + max2(uy, uw) * hy, s_sound = ck * (hx + hy);
    const Real s = (g.nx > 1 ? (max2(ux, uw) + ck) / g.dx : Real(0)) + (g.ny > 1 ? (max2(uy, uw) + ck) / g.dy : Real(0));
    // A dilute cell may end pressureless, and then only its own content and the pressure of the
    // cell it rests on hold against gravity's explicit part (at most 2 |g_d| Phi dt^2 / h,
    // kernels/allspeed.hpp). With nothing dense below it (along g's main axis) that is free fall,
    // limited by its gravity drain 2 |g|. On a dense cell (a surface skin) it is held by pressure,
    // but can still fall as a free layer within a step: the free-fall time of a cell, |g| (steps
    // of seconds at a resting surface made the skin and its dust burst at 0.1 m/s). A dense cell
    // is held by its pressure: its net acceleration counts (0 at rest, so a resting bed's step is
    // unlimited).
    const bool along_x = kmath::fabs(gx) > kmath::fabs(gy);
    const Real g_main = along_x ? gx : gy;
    const int below = g_main < 0 ? -1 : 1;
    const Real Phi_below = along_x ? W(wPhi, k, j, i + below) : W(wPhi, k, j + below, i);
    const bool dilute = Phi < Phi0;
    const Real fall = g_main != 0 && Phi_below >= Phi0 ? Real(1) : Real(2);
    Real ax, ay;
    cell_acceleration(W, Ax, Ay, Bx, By, Mx, My, pf, FaceSet::All, k, j, i, ax, ay);
    ax = dilute ? fall * kmath::fabs(gx) : kmath::fabs(ax) / Phi;
    ay = dilute ? fall * kmath::fabs(gy) : kmath::fabs(ay) / Phi;
    const Real a = (g.nx > 1 ? ax / g.dx : Real(0)) + (g.ny > 1 ? ay / g.dy : Real(0));
    // The reason: the largest of the three parts (the flow's, the kinetic sound's, the acceleration's).
    const Real s_acc = kmath::sqrt(cfl * a);
    const StepReason why = s_acc > max2(s_flow, s_sound) ? StepReason::Acceleration
                           : s_sound > s_flow            ? StepReason::KineticSound
                           : uw > max2(ux, uy)           ? StepReason::WallSpeed
                                                         : StepReason::Advection;
    offer_rate(r, g, k, j, i, Real(0.5) * (s + kmath::sqrt(s * s + 4 * cfl * a)), why);
  }, RateLoc(rate));
  limit = decode_step_limit(g, rate);
  return rate.val > 0 ? cfl / rate.val : Real(1e30);
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::classify_faces(const Array4& W, const Array4& P, const int pc, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Material mat = setup_.material;
  const Array3 Mx = Mx_, My = My_;
  const Real wx = dt * dt / (g.dx * g.dx), wy = dt * dt / (g.dy * g.dy);
  const auto compliance = KOKKOS_LAMBDA(const int k, const int j, const int i) {
    return pressure_compliance(W(wPhi, k, j, i), P(pc, k, j, i), W(wT, k, j, i), phimax(W(wC, k, j, i), mat.packing),
                               mat.Phi0, mat.T0);
  };
  par_for("allspeed_classify_faces_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Mx(k, j, i) = pf.aperture(0, k, j, i) > 0 && pressure_solve_face(compliance(k, j, i - 1), compliance(k, j, i), wx)
                      ? Real(1) : Real(0);
  });
  par_for("allspeed_classify_faces_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    My(k, j, i) = pf.aperture(1, k, j, i) > 0 && pressure_solve_face(compliance(k, j - 1, i), compliance(k, j, i), wy)
                      ? Real(1) : Real(0);
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::face_accelerations(const Array4& W, const Array4& P, const int pc) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], vac = setup_.Phi_vacuum, Phi0 = setup_.material.Phi0;
  const Array3 Ax = Ax_, Ay = Ay_, Bx = Bx_, By = By_, Mx = Mx_, My = My_;
  // The solve's faces: the face acceleration (A). The others: the left cell's push (A), the right's (B).
  const auto face = KOKKOS_LAMBDA(const Array3& A, const Array3& B, const Array3& M, const int d, const Real gd,
                                  const Real h, const int k, const int j, const int i) {
    const int jl = d == 0 ? j : j - 1, il = d == 0 ? i - 1 : i;
    const Real PL = W(wPhi, k, jl, il), PR = W(wPhi, k, j, i), pL = P(pc, k, jl, il), pR = P(pc, k, j, i);
    if (!(pf.aperture(d, k, j, i) > 0)) {
      A(k, j, i) = 0;
      B(k, j, i) = 0;
    } else if (M(k, j, i) > 0) {
      A(k, j, i) = face_acceleration(gravity_face_Phi(PL, PR, gd, vac), pL, pR, gd, h);
      B(k, j, i) = 0;
    } else {
      // Closing in, a contact: shared by mass, as the solve's faces (split, a bed at 100 g broke up,
      // and a landing layer fell into the bed under it unchecked, beyond Phimax).
      const Real a = face_acceleration(Real(0.5) * (PL + PR), pL, pR, gd, h);
      const Real kL = pf.volume(k, jl, il), kR = pf.volume(k, j, i);
      Real Af = a * kL * impulse_share(PL, kL, PR, kR), Bf = a * kR * impulse_share(PR, kR, PL, kL);
      if (free_surface(PL, PR, Phi0)) {
        free_surface_pushes(face_prim(W, d, k, jl, il, pL), face_prim(W, d, k, j, i, pR), gd, h, Phi0, Af, Bf);
      }
      A(k, j, i) = Af;
      B(k, j, i) = Bf;
    }
  };
  par_for("allspeed_face_acceleration_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Ax, Bx, Mx, 0, gx, g.dx, k, j, i);
  });
  par_for("allspeed_face_acceleration_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Ay, By, My, 1, gy, g.dy, k, j, i);
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::segregation_speeds(const Array4& W, const Array4& gamma) const {
  if (!kSeg) return;
  const Grid g = setup_.grid;
  const Real S0 = setup_.S0, gx = setup_.gravity[0], gy = setup_.gravity[1];
  const Array3 Qx = Qx_, Qy = Qy_;
  if (setup_.segregation_law == SegregationLaw::ShearRate) {
    const Real S = setup_.shear_rate_coefficient;
    Real n[2];
    gravity_direction(setup_, n);
    const Real nx = n[0], ny = n[1];
    par_for("allspeed_shear_segregation_speed_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      Qx(k, j, i) = shear_rate_q_n(S, min2(gamma(0, k, j, i - 1), gamma(0, k, j, i)), nx);
    });
    par_for("allspeed_shear_segregation_speed_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      Qy(k, j, i) = shear_rate_q_n(S, min2(gamma(0, k, j - 1, i), gamma(0, k, j, i)), ny);
    });
    return;
  }
  par_for("allspeed_segregation_speed_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Qx(k, j, i) = segregation_q_n(S0, min2(W(wT, k, j, i - 1), W(wT, k, j, i)), gx);
  });
  par_for("allspeed_segregation_speed_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Qy(k, j, i) = segregation_q_n(S0, min2(W(wT, k, j - 1, i), W(wT, k, j, i)), gy);
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::add_cell_acceleration(const Array4& W, const Array4& U, const Real scale,
                                                   const FaceSet set) const {
  const Array3 Ax = Ax_, Ay = Ay_, Bx = Bx_, By = By_, Mx = Mx_, My = My_;
  const Real vac = setup_.Phi_vacuum;
  const Faces pf = plane_faces(setup_, eb_);
  par_for("allspeed_add_acceleration", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (!(W(wPhi, k, j, i) > vac)) return;
    Real ax, ay;
    cell_acceleration(W, Ax, Ay, Bx, By, Mx, My, pf, set, k, j, i, ax, ay);
    U(kMx, k, j, i) += scale * ax;
    U(kMy, k, j, i) += scale * ay;
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::explicit_mass_flux(const Array4& W, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], vac = setup_.Phi_vacuum;
  const Array3 Ex = Ex_, Ey = Ey_, b = b_, Mx = Mx_, My = My_;
  const Limiter lim = setup_.limiter;
  // Advection by the face-mean velocity with the upwind side's MUSCL Phi (first order, the dust a
  // drum's rising surface shed by numerical diffusion filled the drum above it within a second),
  // plus gravity on the pressure solve's faces (an explicit face's went to the momentum,
  // FaceSet::Explicit).
  const Material mat = setup_.material;
  const auto face = KOKKOS_LAMBDA(const Array3& E, const Array3& M, const int d, const Real gd, const Real h,
                                  const int k, const int j, const int i) {
    if (!(pf.aperture(d, k, j, i) > 0)) {
      E(k, j, i) = 0;
      return;
    }
    const FaceStencil st = face_stencil(pf, d, k, j, i);
    const Real PL = W(wPhi, k, st.jl, st.il), PR = W(wPhi, k, j, i);
    FaceStates s = muscl_face(W(wPhi, k, st.jll, st.ill), PL, PR, W(wPhi, k, st.jr, st.ir), lim);
    const Real u_f = Real(0.5) * (W(wUx + d, k, st.jl, st.il) + W(wUx + d, k, j, i));
    Real merge = 0;
    if (!(M(k, j, i) > 0) && gd != 0) {
      const int jl = st.jl, il = st.il;
      const CellPrim L = face_prim(W, d, k, jl, il, W(wP, k, jl, il)), R = face_prim(W, d, k, j, i, W(wP, k, j, i));
      // A resting skin's high face carries only its atmosphere's top (kernels/allspeed.hpp): the
      // face's upper cell along -g, resting on the cell beyond it.
      if (gd < 0) {
        s.left *= skin_top_factor(L, face_prim(W, d, k, st.jll, st.ill, W(wP, k, st.jll, st.ill)), gd, h, mat.Phi0);
      } else {
        s.right *= skin_top_factor(R, face_prim(W, d, k, st.jr, st.ir, W(wP, k, st.jr, st.ir)), gd, h, mat.Phi0);
      }
      // A resting skin falls into the dense cell under it where that cell has room (the explicit
      // scheme's skin merge, kernels/hydrostatic.hpp); at most half the skin per step (of a cut
      // cell's content, through the open part of the face).
      merge = face_skin_merge_flux(L, R, gd, h, mat, vac);
      const Real skin_volume = gd < 0 ? pf.volume(k, j, i) : pf.volume(k, jl, il);
      const Real per_step = h / (dt * pf.aperture(d, k, j, i));
      const Real cap = Real(0.5) * (gd < 0 ? PR : PL) * skin_volume * per_step;
      merge = clamp(merge, -cap, cap);
      // And the converse: a resting top row packed beyond its support sheds the excess up into the
      // skin (kernels/allspeed.hpp), at most half of it per step.
      const Real row_volume = gd < 0 ? pf.volume(k, jl, il) : pf.volume(k, j, i);
      merge += face_surface_shed_flux(L, R, gd, h, mat, Real(0.5) * row_volume * per_step);
    }
    E(k, j, i) = upwind_mass_flux(PL, PR, s.left, s.right, u_f, vac) + merge +
                 M(k, j, i) * dt * gravity_face_Phi(PL, PR, gd, vac) * gd;
  };
  par_for("allspeed_explicit_flux_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Ex, Mx, 0, gx, g.dx, k, j, i);
  });
  par_for("allspeed_explicit_flux_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Ey, My, 1, gy, g.dy, k, j, i);
  });
  const Real cx = dt / g.dx, cy = dt / g.dy;
  par_for("allspeed_rhs", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = pf.volume(k, j, i);
    b(k, j, i) = kap > 0 ? W(wPhi, k, j, i) - (cx * (pf.aperture(0, k, j, i + 1) * Ex(k, j, i + 1) - pf.aperture(0, k, j, i) * Ex(k, j, i)) +
                                               cy * (pf.aperture(1, k, j + 1, i) * Ey(k, j + 1, i) - pf.aperture(1, k, j, i) * Ey(k, j, i))) / kap
                         : Real(0);
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::conservative_update(const Array4& W, const Array4& U, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Array4 P = P_, Gx = Gx_, Gy = Gy_;
  const Array3 Ex = Ex_, Ey = Ey_, Ax = Ax_, Ay = Ay_, Bx = Bx_, By = By_, Mx = Mx_, My = My_;
  const Real vac = setup_.Phi_vacuum;
  const Limiter lim = setup_.limiter;
  // Face fluxes of Phi, Phi T, phi (segregation follows in substeps) and momentum (the upwind side's MUSCL T, c
  // and velocity; first order, c spread as far as the explicit scheme's c at half its grid) through the low face of (k, j, i) in direction d, from the left cell L
  // to (k, j, i). Momentum rides on the same mass flux as Phi: a cell that fills takes the
  // velocity of what flows in (advected by the predicted flux instead, the momentum reaching a
  // nearly empty cell did not match its mass, and dust above a bed shot up at metres per second).
  const auto face = KOKKOS_LAMBDA(const Array4& G, const Array3& E, const Array3& M, const int d, const Real h,
                                  const int k, const int j, const int i) {
    const Real ap = pf.aperture(d, k, j, i);
    if (!(ap > 0)) {
      for (int c = 0; c < 5; ++c) G(c, k, j, i) = 0;
      return;
    }
    const FaceStencil st = face_stencil(pf, d, k, j, i);
    const int jl = st.jl, il = st.il;
    const auto muscl = [&](const int v) {
      return muscl_face(W(v, k, st.jll, st.ill), W(v, k, jl, il), W(v, k, j, i), W(v, k, st.jr, st.ir), lim);
    };
    // Per unit face length; times the aperture, the flux through the open part of the face.
    const Real F = E(k, j, i) - M(k, j, i) * dt * (P(0, k, j, i) - P(0, k, jl, il)) / h;
    G(0, k, j, i) = ap * F;
    const FaceStates sT = muscl(wT);
    G(1, k, j, i) = ap * F * (F >= 0 ? sT.left : sT.right);
    for (int c = 0; c < 2; ++c) {
      const FaceStates s = muscl(wUx + c);
      G(3 + c, k, j, i) = ap * F * (F >= 0 ? s.left : s.right);
    }
    if (kSeg) {  // not if constexpr: CUDA rejects a capture first made inside one
      // Advection only: the segregation flux follows in substeps (segregation_substep).
      const FaceStates sc = muscl(wC);
      G(2, k, j, i) = ap * F * (F >= 0 ? sc.left : sc.right);
    } else {
      G(2, k, j, i) = 0;
    }
  };
  par_for("allspeed_fluxes_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gx, Ex, Mx, 0, g.dx, k, j, i);
  });
  par_for("allspeed_fluxes_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gy, Ey, My, 1, g.dy, k, j, i);
  });
  const Real cx = dt / g.dx, cy = dt / g.dy;
  par_for("allspeed_conservative_update", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) return;  // covered
    Real d[5];
    for (int c = 0; c < 5; ++c)
      d[c] = (cx * (Gx(c, k, j, i + 1) - Gx(c, k, j, i)) + cy * (Gy(c, k, j + 1, i) - Gy(c, k, j, i))) / kap;
    const Real Phi = U(kPhi, k, j, i) - d[0];
    U(kPhi, k, j, i) = Phi;
    const bool filled = Phi > vac;
    U(kPT, k, j, i) = filled ? U(kPT, k, j, i) - d[1] : Real(0);
    if constexpr (kSeg) U(kSmall, k, j, i) -= d[2];
    Real ax, ay;
    // The pressure solve's faces, shared by Phi^n as in the predictor (the explicit ones acted there).
    cell_acceleration(W, Ax, Ay, Bx, By, Mx, My, pf, FaceSet::Implicit, k, j, i, ax, ay);
    U(kMx, k, j, i) = filled ? U(kMx, k, j, i) - d[3] + dt * ax : Real(0);
    U(kMy, k, j, i) = filled ? U(kMy, k, j, i) - d[4] + dt * ay : Real(0);
  });
}

template <bool kSeg>
int FlowAllSpeedStep<kSeg>::segregation_substeps(const Array4& U, const Real dt) const {
  if (!kSeg) return 0;
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Array3 Qx = Qx_, Qy = Qy_;
  const Real vac = setup_.Phi_vacuum;
  Real rate = 0;
  par_reduce("allspeed_segregation_rate", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    if (!(U(kPhi, k, j, i) > vac)) return;
    if (pf.volume(k, j, i) < Real(0.5)) return;  // small cut cells: state redistribution of the update
    const Real qx = max2(kmath::fabs(Qx(k, j, i)), kmath::fabs(Qx(k, j, i + 1)));
    const Real qy = max2(kmath::fabs(Qy(k, j, i)), kmath::fabs(Qy(k, j + 1, i)));
    r = max2(r, (g.nx > 1 ? qx / g.dx : Real(0)) + (g.ny > 1 ? qy / g.dy : Real(0)));
  }, Kokkos::Max<Real>(rate));
  if (!(rate > 0)) return 0;
  return int(kmath::ceil(dt * rate / setup_.cfl));
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::segregation_substep(const Array4& U, const Real dt_sub) const {
  if (!kSeg) return;
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Array4 Gx = Gx_, Gy = Gy_;
  const Array3 Qx = Qx_, Qy = Qy_;
  const Real vac = setup_.Phi_vacuum;
  const Limiter lim = setup_.limiter;
  const auto face = KOKKOS_LAMBDA(const Array4& G, const Array3& Q, const int d, const int k, const int j, const int i) {
    const Real ap = pf.aperture(d, k, j, i);
    if (!(ap > 0)) {
      G(2, k, j, i) = 0;
      return;
    }
    const FaceStencil st = face_stencil(pf, d, k, j, i);
    const auto c = [&](const int jc, const int ic) { return small_fraction(U(kSmall, k, jc, ic), U(kPhi, k, jc, ic), vac); };
    const FaceStates sc = muscl_face(c(st.jll, st.ill), c(st.jl, st.il), c(j, i), c(st.jr, st.ir), lim);
    // The segregation flux too crosses only the open part of a cut face.
    const Real Phi_f = min2(U(kPhi, k, st.jl, st.il), U(kPhi, k, j, i));
    G(2, k, j, i) = ap * godunov_segregation_flux(Phi_f * sc.left, Phi_f * sc.right, Phi_f, Real(0), Q(k, j, i));
  };
  par_for("allspeed_segregation_flux_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gx, Qx, 0, k, j, i);
  });
  par_for("allspeed_segregation_flux_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gy, Qy, 1, k, j, i);
  });
  const Real cx = dt_sub / g.dx, cy = dt_sub / g.dy;
  // Bounded by construction: the substep's CFL leaves out the small cut cells, whose outflow could
  // then exceed their content (phi -0.18 at Phi 0.68 in a 0.4% cell of the fast drum), and the
  // state redistribution after the step, a convex average, spread that below 0 (-1.9e-17 in cells of
  // c = 0 nearby). Each cell keeps the share of its small outflow its phi covers and of its large
  // outflow (the small inflow) its Phi - phi covers; a face takes the smaller share of its two
  // donors. Conservative (face fluxes scaled), and 1 wherever the CFL holds.
  const Array4 keep = keep_;
  par_for("allspeed_segregation_shares", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) {
      keep(0, k, j, i) = keep(1, k, j, i) = 1;
      return;
    }
    const Real f[4] = {-cx * Gx(2, k, j, i), cx * Gx(2, k, j, i + 1), -cy * Gy(2, k, j, i), cy * Gy(2, k, j + 1, i)};
    Real out = 0, in = 0;  // small leaving, small entering (large leaving)
    for (const Real q : f) {
      out += max2(q, Real(0));
      in += max2(-q, Real(0));
    }
    // A small cut cell may start overdrawn (the update's own overshoot): it then gives nothing.
    const Real small = max2(kap * U(kSmall, k, j, i), Real(0));
    const Real large = max2(kap * (U(kPhi, k, j, i) - U(kSmall, k, j, i)), Real(0));
    keep(0, k, j, i) = out > small ? small / out : Real(1);
    keep(1, k, j, i) = in > large ? large / in : Real(1);
  });
  fill_ghosts(g, setup_.bc, allspeed::scalar_parity(), keep);  // periodic images; a wall face has no flux
  // Each face once: the small flux F > 0 leaves its low cell (the large one its high cell).
  const auto limit = KOKKOS_LAMBDA(const Array4& G, const int d, const int k, const int j, const int i) {
    const int jl = d == 1 ? j - 1 : j, il = d == 0 ? i - 1 : i;
    const Real F = G(2, k, j, i);
    G(2, k, j, i) = F * (F > 0 ? min2(keep(0, k, jl, il), keep(1, k, j, i)) : min2(keep(0, k, j, i), keep(1, k, jl, il)));
  };
  par_for("allspeed_segregation_limit_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    limit(Gx, 0, k, j, i);
  });
  par_for("allspeed_segregation_limit_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    limit(Gy, 1, k, j, i);
  });
  par_for("allspeed_segregation_update", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) return;  // covered
    U(kSmall, k, j, i) -=
        (cx * (Gx(2, k, j, i + 1) - Gx(2, k, j, i)) + cy * (Gy(2, k, j + 1, i) - Gy(2, k, j, i))) / kap;
  });
}

template class FlowAllSpeedStep<false>;
template class FlowAllSpeedStep<true>;

}  // namespace gf
