#include "physics/flow/flow_allspeed.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "io/text_format.hpp"
#include "kernels/allspeed.hpp"
#include "kernels/closures.hpp"
#include "kernels/eos_inverse.hpp"
#include "kernels/reconstruct.hpp"
#include "kernels/segregation.hpp"
#include "mesh/boundary.hpp"
#include "physics/flow/flow_layout.hpp"
#include "physics/state_check.hpp"
#include "solvers/vector_ops.hpp"

namespace gf {

using namespace flow;

namespace {

// Faces of the interior [il, iu) x [jl, ju): plane walls close a side, every other plane side is
// periodic (the builders reject outflow with the implicit step); with a drum, the cut-cell
// apertures close the faces the wall covers and the volume fractions scale the cells.
struct Faces {
  int il, iu, jl, ju;
  bool wall_lo[2], wall_hi[2];
  bool eb;
  Array3 kappa, ax, ay;  // with eb only

  // Is the low face of cell (j, i) in direction d a plane wall?
  KOKKOS_INLINE_FUNCTION bool wall_face(int d, int j, int i) const {
    if (d == 0) return (i == il && wall_lo[0]) || (i == iu && wall_hi[0]);
    return (j == jl && wall_lo[1]) || (j == ju && wall_hi[1]);
  }
  // Open fraction of the low face of (k, j, i) in direction d: 0 at a wall.
  KOKKOS_INLINE_FUNCTION Real aperture(int d, int k, int j, int i) const {
    if (wall_face(d, j, i)) return 0;
    return eb ? (d == 0 ? ax(k, j, i) : ay(k, j, i)) : Real(1);
  }
  // Aperture of the face of interior cell (j, i) on side s (-1, +1) of direction d.
  KOKKOS_INLINE_FUNCTION Real side_aperture(int d, int s, int k, int j, int i) const {
    return s < 0 ? aperture(d, k, j, i) : aperture(d, k, d == 1 ? j + 1 : j, d == 0 ? i + 1 : i);
  }
  KOKKOS_INLINE_FUNCTION Real volume(int k, int j, int i) const { return eb ? kappa(k, j, i) : Real(1); }
  // The interior neighbour of interior cell (j, i) across its face on side s (-1, +1) of direction
  // d, wrapped where periodic; false at a plane wall.
  KOKKOS_INLINE_FUNCTION bool neighbour(int d, int s, int j, int i, int& jn, int& in) const {
    jn = j;
    in = i;
    int& q = d == 0 ? in : jn;
    const int lo = d == 0 ? il : jl, hi = d == 0 ? iu : ju;
    q += s;
    if (q < lo) {
      if (wall_lo[d]) return false;
      q = hi - 1;
    } else if (q >= hi) {
      if (wall_hi[d]) return false;
      q = lo;
    }
    return true;
  }
};

Faces plane_faces(const FlowSetup& s, const EBGeometry& eb) {
  const Grid& g = s.grid;
  Faces f{g.ng, g.ng + g.nx, g.ng, g.ng + g.ny, {false, false}, {false, false}, s.drum, eb.kappa, eb.ax, eb.ay};
  for (int d = 0; d < 2; ++d) {
    f.wall_lo[d] = s.bc.lo[d] == BoundaryKind::Wall;
    f.wall_hi[d] = s.bc.hi[d] == BoundaryKind::Wall;
  }
  return f;
}

// Faces of direction d: the low faces of the interior cells plus the last high face.
Box face_box(const Grid& g, int d) {
  Box b = g.interior();
  if (d == 0) ++b.iu;
  else ++b.ju;
  return b;
}

// The acceleration of the momentum density of cell (k, j, i): its shares of its open faces'
// impulses (a wall carries none: it holds the material through the mass flux it stops).
KOKKOS_INLINE_FUNCTION void cell_acceleration(const Array4& W, const Array3& Ax, const Array3& Ay, const Faces& f,
                                              const int k, const int j, const int i, Real& ax, Real& ay) {
  const Real Phi = W(wPhi, k, j, i), kap = f.volume(k, j, i);
  const auto share = [&](int kk, int jj, int ii) { return impulse_share(Phi, kap, W(wPhi, kk, jj, ii), f.volume(kk, jj, ii)); };
  ax = f.aperture(0, k, j, i) * Ax(k, j, i) * share(k, j, i - 1) +
       f.aperture(0, k, j, i + 1) * Ax(k, j, i + 1) * share(k, j, i + 1);
  ay = f.aperture(1, k, j, i) * Ay(k, j, i) * share(k, j - 1, i) +
       f.aperture(1, k, j + 1, i) * Ay(k, j + 1, i) * share(k, j + 1, i);
}

// A row whose dPhi/dp exceeds its couplings by this factor is solved on its own (its neighbours'
// corrections change its own by less than 1/kStiffRow of theirs).
constexpr Real kStiffRow = 1e12;
constexpr Real kRoundOff = 2.220446049250313e-16;  // double's epsilon

MirrorParity scalar_parity() {
  MirrorParity m;
  m.nvar = 2;
  for (auto& d : m.sign) d[0] = d[1] = 1;
  return m;
}

}  // namespace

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
Real FlowAllSpeedStep<kSeg>::stable_dt(const Array4& W) const {
  face_accelerations(W, W, wP);
  const Grid g = setup_.grid;
  const Real S0 = kSeg ? setup_.S0 : Real(0), cfl = setup_.cfl, vac = setup_.Phi_vacuum;
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], Phi0 = setup_.material.Phi0;
  const Real gabs = kmath::sqrt(gx * gx + gy * gy);
  const Material mat = setup_.material;
  const Array3 Ax = Ax_, Ay = Ay_;
  const Faces pf = plane_faces(setup_, eb_);
  Real rate = 0;
  par_reduce("allspeed_stable_dt", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    const Real Phi = W(wPhi, k, j, i);
    if (!(Phi > vac)) return;
    if (pf.volume(k, j, i) < Real(0.5)) return;  // small cut cells: state redistribution of the update
    const Real T = W(wT, k, j, i);
    const Real q = S0 * safe_sqrt(T) * gabs;
    // The kinetic part of the sound speed, G sqrt(T): the step lags T in the pressure solve, and T
    // feeds back on the pressure through G (up to 1e12 near packing): taken explicitly it must be
    // resolved (a bed pressed under 100 g heated to T ~ 1e3 m^2/s^2 within five steps of 230x the
    // acoustic CFL). A cold bed's sound (the yield part) stays implicit.
    const Real ck = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing)) * safe_sqrt(T);
    // The speed the cell reaches within the step: |u| + dt |A| / Phi. Solve dt (s + dt a) = cfl.
    const Real s = (g.nx > 1 ? (kmath::fabs(W(wUx, k, j, i)) + q + ck) / g.dx : Real(0)) +
                   (g.ny > 1 ? (kmath::fabs(W(wUy, k, j, i)) + q + ck) / g.dy : Real(0));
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
    cell_acceleration(W, Ax, Ay, pf, k, j, i, ax, ay);
    ax = dilute ? fall * kmath::fabs(gx) : kmath::fabs(ax) / Phi;
    ay = dilute ? fall * kmath::fabs(gy) : kmath::fabs(ay) / Phi;
    const Real a = (g.nx > 1 ? ax / g.dx : Real(0)) + (g.ny > 1 ? ay / g.dy : Real(0));
    r = max2(r, Real(0.5) * (s + kmath::sqrt(s * s + 4 * cfl * a)));
  }, Kokkos::Max<Real>(rate));
  return rate > 0 ? cfl / rate : Real(1e30);
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::face_accelerations(const Array4& W, const Array4& P, const int pc) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], vac = setup_.Phi_vacuum;
  const Array3 Ax = Ax_, Ay = Ay_;
  par_for("allspeed_face_acceleration_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Ax(k, j, i) = !(pf.aperture(0, k, j, i) > 0) ? Real(0)
                                        : face_acceleration(W(wPhi, k, j, i - 1), W(wPhi, k, j, i), P(pc, k, j, i - 1),
                                                            P(pc, k, j, i), gx, g.dx, vac);
  });
  par_for("allspeed_face_acceleration_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Ay(k, j, i) = !(pf.aperture(1, k, j, i) > 0) ? Real(0)
                                        : face_acceleration(W(wPhi, k, j - 1, i), W(wPhi, k, j, i), P(pc, k, j - 1, i),
                                                            P(pc, k, j, i), gy, g.dy, vac);
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::add_cell_acceleration(const Array4& W, const Array4& U, const Real scale) const {
  const Array3 Ax = Ax_, Ay = Ay_;
  const Real vac = setup_.Phi_vacuum;
  const Faces pf = plane_faces(setup_, eb_);
  par_for("allspeed_add_acceleration", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (!(W(wPhi, k, j, i) > vac)) return;
    Real ax, ay;
    cell_acceleration(W, Ax, Ay, pf, k, j, i, ax, ay);
    U(kMx, k, j, i) += scale * ax;
    U(kMy, k, j, i) += scale * ay;
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::explicit_mass_flux(const Array4& W, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1], vac = setup_.Phi_vacuum;
  const Array3 Ex = Ex_, Ey = Ey_, b = b_;
  par_for("allspeed_explicit_flux_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (!(pf.aperture(0, k, j, i) > 0)) {
      Ex(k, j, i) = 0;
      return;
    }
    const Real PL = W(wPhi, k, j, i - 1), PR = W(wPhi, k, j, i);
    Ex(k, j, i) = upwind_mass_flux(PL, PR, Real(0.5) * (W(wUx, k, j, i - 1) + W(wUx, k, j, i))) +
                  dt * gravity_face_Phi(PL, PR, gx, vac) * gx;
  });
  par_for("allspeed_explicit_flux_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (!(pf.aperture(1, k, j, i) > 0)) {
      Ey(k, j, i) = 0;
      return;
    }
    const Real PL = W(wPhi, k, j - 1, i), PR = W(wPhi, k, j, i);
    Ey(k, j, i) = upwind_mass_flux(PL, PR, Real(0.5) * (W(wUy, k, j - 1, i) + W(wUy, k, j, i))) +
                  dt * gravity_face_Phi(PL, PR, gy, vac) * gy;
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
void FlowAllSpeedStep<kSeg>::prepare_pressure(const Array4& W) const {
  const Array4 P = P_;
  const Material mat = setup_.material;
  const bool known = pressure_known_;
  par_for("allspeed_prepare_pressure", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real T = W(wT, k, j, i);
    if (!known) {
      P(0, k, j, i) = W(wP, k, j, i);
    } else if (T != P(1, k, j, i)) {
      const Real Phi = W(wPhi, k, j, i);
      const Real G = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing));
      P(0, k, j, i) = max2(P(0, k, j, i) + Phi * G * (T - P(1, k, j, i)), Real(0));
    }
    P(1, k, j, i) = T;
  });
  pressure_known_ = true;
  fill_pressure_ghosts();
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::fill_pressure_ghosts() const {
  fill_ghosts(setup_.grid, setup_.bc, scalar_parity(), P_);
}

// r = b - Phi_eos(p) - T p over the interior; a = dPhi/dp; local rows and their own corrections.
// Returns the largest |r| relative to its cell's tolerance over the cells that are not
// pressureless (converged: <= 1), and the smallest Phi a pressureless cell keeps (negative: the
// step empties it, no pressure can help).
template <bool kSeg>
typename FlowAllSpeedStep<kSeg>::NewtonResidual FlowAllSpeedStep<kSeg>::newton_residual(const Array4& W,
                                                                                        const Real p_scale) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Material mat = setup_.material;
  const Array4 P = P_;
  const Array3 b = b_, r = r_, a = a_, dp = dp_;
  const IArray3 local = local_;
  const Real wx = wx_, wy = wy_;
  Real rmax = 0;
  par_reduce("allspeed_newton_residual", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) {
    const Real p = P(0, k, j, i);
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) {  // covered: no material, no pressure
      r(k, j, i) = 0;
      a(k, j, i) = 0;
      dp(k, j, i) = 0;
      local(k, j, i) = 2;
      return;
    }
    // Per unit cell volume: couplings A_f dt^2 / (V h_f) = aperture dt^2 / (kappa h^2).
    Real Tp = 0, wsum = 0, wTp_abs = 0;
    for (int d = 0; d < 2; ++d)
      for (int s = -1; s <= 1; s += 2) {
        int jn, in;
        if (!pf.neighbour(d, s, j, i, jn, in)) continue;
        const Real w = pf.side_aperture(d, s, k, j, i) * (d == 0 ? wx : wy) / kap;
        wsum += w;
        Tp += w * (p - P(0, k, jn, in));
        wTp_abs += w * (kmath::fabs(p) + kmath::fabs(P(0, k, jn, in)));
      }
    const Real T = W(wT, k, j, i);
    const Real Pm = phimax(W(wC, k, j, i), mat.packing);
    const Real avail = b(k, j, i) - Tp;  // the Phi the cell ends with at this pressure field
    const bool pressureless = p <= 0 && avail <= (T > 0 ? Real(0) : mat.Phi0);
    if (pressureless) {
      r(k, j, i) = avail;  // its Phi (the failure check reads it), not a residual
      a(k, j, i) = 0;
      dp(k, j, i) = 0;
      local(k, j, i) = 2;
      return;
    }
    const Real Phi = Phi_from_pressure(p, T, Pm, mat.Phi0, mat.T0, avail);
    const Real res = avail - Phi;
    const Real dPdp = dPhi_dpressure(p, T, Pm, mat.Phi0, mat.T0);
    r(k, j, i) = res;
    a(k, j, i) = dPdp;
    const bool stiff = dPdp > kStiffRow * wsum;
    local(k, j, i) = stiff ? 1 : 0;
    dp(k, j, i) = stiff ? res / (dPdp + wsum) : Real(0);
    // Tolerance: the round-off of the residual's own terms, or a pressure error of 1e-15 of the
    // largest pressure, whichever is larger. A tolerance on Phi alone left pressure errors of
    // r / (dPhi/dp), 50x larger in a packed bed, which kicked a resting bed to 1e-11 m/s.
    const Real round = 4 * kRoundOff * (kmath::fabs(b(k, j, i)) + Phi + wTp_abs);
    const Real tol = round + Real(1e-15) * p_scale * (dPdp + wsum);
    acc = max2(acc, kmath::fabs(res) / tol);
  }, Kokkos::Max<Real>(rmax));
  Real min_free = 1e30;
  // Small cut cells (kappa < 1/2) may overshoot: the state redistribution after the update merges
  // them with their neighbours, as after each explicit stage (the bounds are checked after it).
  par_reduce("allspeed_pressureless_min", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) {
    if (local(k, j, i) == 2 && pf.volume(k, j, i) >= Real(0.5)) acc = min2(acc, r(k, j, i));
  }, Kokkos::Min<Real>(min_free));
  return {rmax, min_free};
}

// The CG system of the rows that are not local: a local neighbour's correction is known, so its
// coupling moves to the right-hand side and stays on the diagonal (symmetric elimination).
template <bool kSeg>
void FlowAllSpeedStep<kSeg>::assemble_newton_system() const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const IArray3 local = local_;
  const Array3 opa = op_.a, opx = op_.wx, opy = op_.wy, a = a_, r = r_, dp = dp_, rhs = rhs_;
  const Real wx = wx_, wy = wy_;
  par_for("allspeed_newton_faces_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    // Face i couples i-1 and i; the periodic wrap face is the first one (cell_stencil.hpp).
    int jn, in;
    const bool open = i < pf.iu && pf.neighbour(0, -1, j, i, jn, in);
    opx(k, j, i) = open && local(k, j, i) == 0 && local(k, jn, in) == 0 ? pf.aperture(0, k, j, i) * wx : Real(0);
  });
  par_for("allspeed_newton_faces_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    int jn, in;
    const bool open = j < pf.ju && pf.neighbour(1, -1, j, i, jn, in);
    opy(k, j, i) = open && local(k, j, i) == 0 && local(k, jn, in) == 0 ? pf.aperture(1, k, j, i) * wy : Real(0);
  });
  par_for("allspeed_newton_cells", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (local(k, j, i) != 0) {
      opa(k, j, i) = 1;
      rhs(k, j, i) = 0;
      return;
    }
    // The row times the cell's volume fraction: symmetric (couplings aperture dt^2 / h^2).
    const Real kap = pf.volume(k, j, i);
    Real diag = kap * a(k, j, i), f = kap * r(k, j, i);
    for (int d = 0; d < 2; ++d)
      for (int s = -1; s <= 1; s += 2) {
        int jn, in;
        if (!pf.neighbour(d, s, j, i, jn, in) || local(k, jn, in) == 0) continue;
        const Real w = pf.side_aperture(d, s, k, j, i) * (d == 0 ? wx : wy);
        diag += w;
        f += w * dp(k, jn, in);
      }
    opa(k, j, i) = diag;
    rhs(k, j, i) = f;
  });
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::newton_update(const Array3& x) const {
  const Array4 P = P_;
  const Array3 dp = dp_;
  const IArray3 local = local_;
  par_for("allspeed_newton_update", setup_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const int l = local(k, j, i);
    if (l == 2) {
      P(0, k, j, i) = 0;
      return;
    }
    P(0, k, j, i) = max2(P(0, k, j, i) + (l == 1 ? dp(k, j, i) : x(k, j, i)), Real(0));
  });
}

template <bool kSeg>
PressureStepStats FlowAllSpeedStep<kSeg>::solve_pressure(const Array4& W, const Real dt) {
  const Grid& g = setup_.grid;
  wx_ = dt * dt / (g.dx * g.dx);
  wy_ = dt * dt / (g.dy * g.dy);
  prepare_pressure(W);  // p^n for the T the solve sees
  const Array4 P = P_;
  Real pmax = 0;
  par_reduce("allspeed_pmax", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& m) {
    m = max2(m, P(0, k, j, i));
  }, Kokkos::Max<Real>(pmax));
  // Round-off of b - Phi(p) - T p is that of its largest terms, Phi ~ 1 and the couplings ~ 4 w p.
  // Mass tolerance of a pressureless cell's Phi (the round-off of its largest terms, Phi ~ 1 and the
  // couplings ~ 4 w p); the Newton iteration has its own per cell (newton_residual).
  const double tol = 1e-14 * (1 + 4 * std::fmax(wx_, wy_) * pmax);
  SolveControls ctl;
  ctl.rtol = 1e-6;  // inexact Newton: each direction to 1e-6, the residual to its tolerance
  ctl.atol = 1e-3 * kRoundOff;
  ctl.max_iterations = setup_.solver_max_iterations;
  PressureStepStats st;
  const int max_newton = 50;
  NewtonResidual res{};
  for (int it = 0;; ++it) {
    res = newton_residual(W, pmax);
    st.residual = res.max_residual;
    if (!std::isfinite(res.max_residual))
      throw NumericalError("implicit pressure step: the mass residual is not finite");
    if (res.max_residual <= 1) break;
    if (it == max_newton)
      throw NumericalError("implicit pressure step: Newton did not converge in " + std::to_string(max_newton) +
                           " iterations (mass residual " + io::format_double(res.max_residual) +
                           " times its tolerance)");
    assemble_newton_system();
    mg_.setup(op_);
    set_zero(g.interior(), x_);
    const SolveStats s = solve_mg_pcg(op_, mg_, rhs_, x_, ws_, ctl);
    if (!s.converged)
      throw NumericalError("implicit pressure step: the Newton system's CG did not converge (relative residual " +
                           io::format_double(s.rel_residual) + " after " + std::to_string(s.iterations) + ")");
    st.cg_iterations += s.iterations;
    newton_update(x_);
    fill_pressure_ghosts();
    ++st.newton_iterations;
  }
  if (res.min_pressureless_Phi < -tol) {
    const IArray3 local = local_;
    const Array3 r = r_, b = b_;
    const Faces pf = plane_faces(setup_, eb_);
    const auto cell = first_cell_where("allspeed_emptied_cell", g, KOKKOS_LAMBDA(const int k, const int j, const int i) {
      return local(k, j, i) == 2 && pf.volume(k, j, i) >= Real(0.5) && r(k, j, i) < -tol;
    });
    std::string where;
    if (cell) {
      const int jj = cell->j + g.ng, ii = cell->i + g.ng;
      auto at = [&](const Array4& v, int c) {
        Real x;
        Kokkos::deep_copy(x, Kokkos::subview(v, c, 0, jj, ii));
        return x;
      };
      Real bv;
      Kokkos::deep_copy(bv, Kokkos::subview(b, 0, jj, ii));
      where = " in cell i = " + std::to_string(cell->i) + ", j = " + std::to_string(cell->j) + " (Phi = " +
              io::format_double(at(W, wPhi)) + ", u = " + io::format_double(at(W, wUx)) + ", " +
              io::format_double(at(W, wUy)) + ", after the explicit fluxes " + io::format_double(bv) + ")";
    }
    throw NumericalError("implicit pressure step: a cell would end with Phi = " +
                         io::format_double(res.min_pressureless_Phi) + where +
                         ": its explicit outflow exceeds its content and no pressure can refill it (step too large)");
  }
  fill_pressure_ghosts();
  return st;
}

template <bool kSeg>
void FlowAllSpeedStep<kSeg>::conservative_update(const Array4& W, const Array4& U, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = plane_faces(setup_, eb_);
  const Array4 P = P_, Gx = Gx_, Gy = Gy_;
  const Array3 Ex = Ex_, Ey = Ey_, Ax = Ax_, Ay = Ay_;
  const Real S0 = setup_.S0, gx = setup_.gravity[0], gy = setup_.gravity[1], vac = setup_.Phi_vacuum;
  const Limiter lim = setup_.limiter;
  // Face fluxes of Phi, Phi T (T upwind), phi (c upwind plus segregation) and momentum (the upwind
  // side's MUSCL velocity) through the low face of (k, j, i) in direction d, from the left cell L
  // to (k, j, i). Momentum rides on the same mass flux as Phi: a cell that fills takes the
  // velocity of what flows in (advected by the predicted flux instead, the momentum reaching a
  // nearly empty cell did not match its mass, and dust above a bed shot up at metres per second).
  const auto face = KOKKOS_LAMBDA(const Array4& G, const Array3& E, const int d, const Real gd, const Real h,
                                  const int k, const int j, const int i) {
    const Real ap = pf.aperture(d, k, j, i);
    if (!(ap > 0)) {
      for (int c = 0; c < 5; ++c) G(c, k, j, i) = 0;
      return;
    }
    const int jl = d == 0 ? j : j - 1, il = d == 0 ? i - 1 : i;
    int jll = d == 0 ? j : j - 2, ill = d == 0 ? i - 2 : i;
    int jr = d == 0 ? j : j + 1, ir = d == 0 ? i + 1 : i;
    // A covered outer stencil cell: one-sided (its slope is zero), as the explicit reconstruction.
    if (pf.eb && !(pf.kappa(k, jll, ill) > 0)) {
      jll = jl;
      ill = il;
    }
    if (pf.eb && !(pf.kappa(k, jr, ir) > 0)) {
      jr = j;
      ir = i;
    }
    // Per unit face length times the aperture: the flux through the open part of the face.
    const Real F = ap * (E(k, j, i) - dt * (P(0, k, j, i) - P(0, k, jl, il)) / h);
    G(0, k, j, i) = F;
    G(1, k, j, i) = F * (F >= 0 ? W(wT, k, jl, il) : W(wT, k, j, i));
    for (int c = 0; c < 2; ++c) {
      const int v = wUx + c;
      const FaceStates s = muscl_face(W(v, k, jll, ill), W(v, k, jl, il), W(v, k, j, i), W(v, k, jr, ir), lim);
      G(3 + c, k, j, i) = F * (F >= 0 ? s.left : s.right);
    }
    if (kSeg) {  // not if constexpr: CUDA rejects a capture first made inside one
      const Real Phi_f = min2(W(wPhi, k, jl, il), W(wPhi, k, j, i));
      const Real q_n = segregation_q_n(S0, min2(W(wT, k, jl, il), W(wT, k, j, i)), gd);
      G(2, k, j, i) = segregation_face_flux(F, W(wC, k, jl, il), W(wC, k, j, i), Phi_f, q_n);
    } else {
      G(2, k, j, i) = 0;
    }
  };
  par_for("allspeed_fluxes_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gx, Ex, 0, gx, g.dx, k, j, i);
  });
  par_for("allspeed_fluxes_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    face(Gy, Ey, 1, gy, g.dy, k, j, i);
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
    cell_acceleration(W, Ax, Ay, pf, k, j, i, ax, ay);  // shares by Phi^n, as in the predictor
    U(kMx, k, j, i) = filled ? U(kMx, k, j, i) - d[3] + dt * ax : Real(0);
    U(kMy, k, j, i) = filled ? U(kMy, k, j, i) - d[4] + dt * ay : Real(0);
  });
}

template class FlowAllSpeedStep<false>;
template class FlowAllSpeedStep<true>;

}  // namespace gf
