// A flow scene's set-up and stepping: primitives, ghosts, the time-step limit, the hyperbolic
// fluxes (plane and cut-cell), the local sources, the explicit and the implicit-pressure step. What it
// reports and keeps (diagnostics, output, solver memory, bounds) is in flow_scene_output.cpp.
#include "physics/flow/flow_scene.hpp"

#include "core/phase_timer.hpp"
#include "kernels/temperature_relaxation.hpp"
#include "physics/flow/flow_allspeed.hpp"
#include "physics/flow/flow_hyperbolic.hpp"
#include "physics/flow/flow_remixing.hpp"
#include "physics/flow/shear_rate.hpp"
#include "physics/flow/flow_viscous.hpp"
#include "physics/flow/velocity_gradient.hpp"
#include "physics/ssp_rk.hpp"

namespace gf {

using namespace flow;

template <bool kSeg>
FlowScene<kSeg>::FlowScene(const FlowSetup& setup) : setup_(setup) {
  StateLayout layout;
  layout.add_scalar("Phi");
  layout.add_vector("Phi_u", 2);
  layout.add_scalar("Phi_T");
  if constexpr (kSeg) layout.add_scalar("phi");
  state_ = make_state(setup.grid, layout);
  parity_ = mirror_parity(layout);
  const Grid& g = setup.grid;
  U0_ = Array4("flow_U0", NV, g.nk(), g.nj(), g.ni());
  dUdt_ = Array4("flow_dUdt", NV, g.nk(), g.nj(), g.ni());
  W_ = Array4("flow_W", kNumPrim, g.nk(), g.nj(), g.ni());
  if (setup.drum) {
    eb_ = build_circle_geometry(g, setup.drum_wall);
    srd_ = std::make_unique<StateRedistribution>(g, eb_);
  }
  face_flux_ = make_face_flux_arrays<NV, true>("flow_face_flux", g);
  if (setup.viscous) viscous_ = std::make_unique<FlowViscousSolver>(setup, eb_);
  if (setup.implicit_pressure) allspeed_ = std::make_unique<FlowAllSpeedStep<kSeg>>(setup, eb_);
  if (kSeg && (setup.remixing_length > 0 || setup.remixing_area > 0)) remixing_ = std::make_unique<FlowRemixing>(setup, eb_);
  if (shear_law()) gamma_ = Array4("flow_shear_rate", 1, g.nk(), g.nj(), g.ni());
}

template <bool kSeg>
FlowScene<kSeg>::~FlowScene() = default;

template <bool kSeg>
void FlowScene<kSeg>::set_primitives(const Array4& Win) {
  const Array4 U = state_.U;
  const Real vac = setup_.Phi_vacuum;
  par_for("flow_set_primitives", state_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = max2(Win(0, k, j, i), Real(0));
    const bool filled = Phi > vac;
    U(kPhi, k, j, i) = Phi;
    U(kMx, k, j, i) = filled ? Phi * Win(1, k, j, i) : Real(0);
    U(kMy, k, j, i) = filled ? Phi * Win(2, k, j, i) : Real(0);
    U(kPT, k, j, i) = filled ? Phi * max2(Win(3, k, j, i), Real(0)) : Real(0);
    if constexpr (kSeg) U(kSmall, k, j, i) = Phi * clamp(Win(4, k, j, i), Real(0), Real(1));
  });
  if (setup_.drum) {  // no material in covered cells
    const Array3 kap = eb_.kappa;
    par_for("flow_zero_covered", state_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      if (kap(k, j, i) <= 0)
        for (int v = 0; v < NV; ++v) U(v, k, j, i) = 0;
    });
  }
  fill(state_.U);
  if (allspeed_) allspeed_->forget_pressure();
}

template <bool kSeg>
void FlowScene<kSeg>::refresh_ghosts() {
  fill(state_.U);
  if (allspeed_) allspeed_->forget_pressure();
  if (viscous_) {
    viscous_->velocity_rates().forget();
    viscous_->temperature_rates().forget();
  }
}

template <bool kSeg>
void FlowScene<kSeg>::fill(const Array4& U) const {
  fill_ghosts(state_.grid, setup_.bc, parity_, U);
}

template <bool kSeg>
void FlowScene<kSeg>::update_primitives() const {
  compute_primitives<kSeg>(state_.grid, setup_.material, setup_.Phi_vacuum, state_.U, W_);
  set_covered_primitives();
}

template <bool kSeg>
void FlowScene<kSeg>::set_covered_primitives() const {
  if (!setup_.drum) return;
  const Array4 W = W_;
  const Array3 kap = eb_.kappa;
  const Grid g = state_.grid;
  const CircleWall wall = setup_.drum_wall;
  const Real om = setup_.omega;
  par_for("flow_covered_primitives", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (kap(k, j, i) > 0) return;
    W(wPhi, k, j, i) = 0;
    W(wUx, k, j, i) = -om * (g.yc(j) - wall.yc);
    W(wUy, k, j, i) = om * (g.xc(i) - wall.xc);
    W(wT, k, j, i) = 0;
    W(wC, k, j, i) = 0;
    W(wP, k, j, i) = 0;
  });
}

template <bool kSeg>
void FlowScene<kSeg>::compute_shear_rates() const {
  update_primitives();
  if (viscous_) viscous_->fill_velocity_ghosts(W_);  // the viscous boundary values, as local_sources
  flow::cell_shear_rates(state_.grid, setup_.bc, W_, setup_.Phi_vacuum, eb_.kappa, gamma_);
}

template <bool kSeg>
Real FlowScene<kSeg>::stable_dt() const {
  update_primitives();
  if (allspeed_) return allspeed_->stable_dt(W_, limit_);
  const bool shear = shear_law();
  if (shear) compute_shear_rates();  // the explicit step's own fastest segregation wave, S gamma_dot
  const Array4 W = W_, gam = gamma_;
  const Grid g = state_.grid;
  const Material mat = setup_.material;
  const Real S0 = kSeg ? setup_.S0 : Real(0);
  const Real gabs = kmath::sqrt(sqr(setup_.gravity[0]) + sqr(setup_.gravity[1]));
  const Real S_shear = gabs > 0 ? setup_.shear_rate_coefficient : Real(0);
  // Cut cells below half a cell are stabilised by state redistribution, not by the time step.
  const bool drum = setup_.drum;
  const Array3 kap = eb_.kappa;
  RateLoc::value_type rl;
  par_reduce("flow_stable_dt", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i,
                                                           RateLoc::value_type& r) {
    if (drum && kap(k, j, i) < Real(0.5)) return;
    const Real cs = safe_sqrt(sound_speed2(W(wPhi, k, j, i), W(wT, k, j, i), W(wC, k, j, i), mat));
    const Real q = shear ? S_shear * gam(0, k, j, i) : S0 * safe_sqrt(W(wT, k, j, i)) * gabs;  // fastest segregation wave
    // A direction with a single cell has no flux differences (its ghosts copy it): no limit from it.
    const Real rx = g.nx > 1 ? (kmath::fabs(W(wUx, k, j, i)) + cs + q) / g.dx : Real(0);
    const Real ry = g.ny > 1 ? (kmath::fabs(W(wUy, k, j, i)) + cs + q) / g.dy : Real(0);
    const Real ri = rx + ry;
    const Real u = max2(kmath::fabs(W(wUx, k, j, i)), kmath::fabs(W(wUy, k, j, i)));
    offer_rate(r, g, k, j, i, ri, cs >= max2(u, q) ? StepReason::Sound : q > u ? StepReason::Segregation
                                                                                 : StepReason::Advection);
  }, RateLoc(rl));
  const Real rate = max2(rl.val, Real(0));
  limit_ = decode_step_limit(g, rl);
  // Gravity accelerates the flow during the step: a pressureless bed at rest (T = 0, Phi <= Phi0) has no
  // wave speed at all, and without this term its first step would be unbounded. Choose dt so that
  // dt (rate + dt a) = cfl, a = sum_d |g_d| / h_d: the CFL number still holds for the speed |u| + |g| dt
  // reached at the end of the step. For g = 0 this is cfl / rate.
  const Real a = (g.nx > 1 ? kmath::fabs(setup_.gravity[0]) / g.dx : Real(0)) +
                 (g.ny > 1 ? kmath::fabs(setup_.gravity[1]) / g.dy : Real(0));
  const Real rate_eff = Real(0.5) * (rate + kmath::sqrt(rate * rate + 4 * setup_.cfl * a));
  if (setup_.cfl * a > rate * rate) limit_ = {StepReason::Gravity};  // gravity's part is the larger
  return rate_eff > 0 ? setup_.cfl / rate_eff : Real(1e30);
}

template <bool kSeg>
FlowFaceFlux<kSeg> FlowScene<kSeg>::face_flux() const {
  FlowFaceFlux<kSeg> ff;
  ff.W = W_;
  ff.grid = state_.grid;
  ff.mat = setup_.material;
  ff.lim = setup_.limiter;
  ff.g[0] = setup_.gravity[0];
  ff.g[1] = setup_.gravity[1];
  ff.Phi_vacuum = setup_.Phi_vacuum;
  ff.S0 = setup_.S0;
  ff.shear_law = shear_law();
  ff.S_shear = setup_.shear_rate_coefficient;
  gravity_direction(setup_, ff.g_hat);
  ff.gamma = gamma_;
  for (int d = 0; d < 2; ++d) {  // with a drum the plane boundaries lie in covered cells
    ff.wall_lo[d] = !setup_.drum && setup_.bc.lo[d] == BoundaryKind::Wall;
    ff.wall_hi[d] = !setup_.drum && setup_.bc.hi[d] == BoundaryKind::Wall;
  }
  ff.eb = setup_.drum;
  ff.kappa = eb_.kappa;
  return ff;
}

template <bool kSeg>
void FlowScene<kSeg>::rhs(const Array4& U, const Array4& dUdt) const {
  compute_primitives<kSeg>(state_.grid, setup_.material, setup_.Phi_vacuum, U, W_);
  if (setup_.drum) {
    set_covered_primitives();
    rhs_embedded(dUdt);
    return;
  }
  flux_divergence<NV>("flow_flux_divergence", state_.grid, face_flux(), face_flux_, dUdt);
}

// Cut-cell update: fluxes through the open part of each face, the wall pressure on the wall segment,
// and in cut cells gravity as an explicit source (the hydrostatic correction assumes full faces).
// Small cells are then stabilised by state redistribution after each stage. Each open face's flux
// and its two hydrostatic corrections are computed once into face_flux_, as in flux_divergence.hpp;
// only full cells add the corrections.
template <bool kSeg>
void FlowScene<kSeg>::rhs_embedded(const Array4& dUdt) const {
  const FlowFaceFlux<kSeg> ff = face_flux();
  const EBGeometry eb = eb_;
  const Grid g = state_.grid;
  const Array4 W = W_;
  const Real gx = setup_.gravity[0], gy = setup_.gravity[1];
  const Box cells = g.interior();
  const Array3 apertures[2] = {eb.ax, eb.ay};
  compute_face_fluxes<NV>("flow_eb_face_flux", g, ff, face_flux_, apertures);
  const Array4 Fx = face_flux_.dir[0], Fy = face_flux_.dir[1];
  par_for("flow_eb_flux_divergence", cells, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = eb.kappa(k, j, i);
    if (kap <= 0) {
      for (int v = 0; v < NV; ++v) dUdt(v, k, j, i) = 0;
      return;
    }
    const Real aps[2][2] = {{eb.ax(k, j, i), eb.ax(k, j, i + 1)}, {eb.ay(k, j, i), eb.ay(k, j + 1, i)}};
    const bool cut = kap < 1 || aps[0][0] < 1 || aps[0][1] < 1 || aps[1][0] < 1 || aps[1][1] < 1;
    Real acc[NV];
    for (int v = 0; v < NV; ++v) acc[v] = 0;
    for (int d = 0; d < 2; ++d) {
      const Array4& F = d == 0 ? Fx : Fy;
      const Real len = d == 0 ? g.dy : g.dx;  // face length
      const int jh = d == 0 ? j : j + 1, ih = d == 0 ? i + 1 : i;
      if (aps[d][0] > 0) {  // low face: this cell is on its right
        for (int v = 0; v < NV; ++v) {
          const Real f = F(v, k, j, i) + (!cut && v == kMx + d ? F(NV + 1, k, j, i) : Real(0));
          acc[v] += aps[d][0] * len * f;
        }
      }
      if (aps[d][1] > 0) {  // high face: this cell is on its left
        for (int v = 0; v < NV; ++v) {
          const Real f = F(v, k, jh, ih) + (!cut && v == kMx + d ? F(NV, k, jh, ih) : Real(0));
          acc[v] -= aps[d][1] * len * f;
        }
      }
    }
    const Real vol = kap * g.dx * g.dy;
    if (cut) {
      const Real Phi = W(wPhi, k, j, i);
      // Wall pressure: the cell's pressure carried hydrostatically from its centroid to the wall's.
      const Real pw = max2(W(wP, k, j, i) + Phi * (gx * (eb.wcx(k, j, i) - eb.vcx(k, j, i)) +
                                                   gy * (eb.wcy(k, j, i) - eb.vcy(k, j, i))), Real(0));
      const Real L = eb.wall_len(k, j, i);
      acc[kMx] -= pw * L * eb.wnx(k, j, i);
      acc[kMy] -= pw * L * eb.wny(k, j, i);
      acc[kMx] += vol * Phi * gx;
      acc[kMy] += vol * Phi * gy;
    }
    for (int v = 0; v < NV; ++v) dUdt(v, k, j, i) = acc[v] / vol;
  });
}

template <bool kSeg>
void FlowScene<kSeg>::local_sources(Real dt) {
  // Heating by the (frozen) velocity gradient and collisional dissipation, integrated exactly.
  update_primitives();
  if (viscous_) viscous_->fill_velocity_ghosts(W_);
  const Array4 U = state_.U, W = W_;
  const Grid g = state_.grid;
  const Material mat = setup_.material;
  const bool symmetric = setup_.stress == ViscousStress::Symmetric;
  const Real vac = setup_.Phi_vacuum;
  const Array3 kap = eb_.kappa;  // empty without a drum
  par_for("flow_local_sources", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = W(wPhi, k, j, i);
    if (!(Phi > vac)) {
      U(kPT, k, j, i) = 0;
      return;
    }
    const VelocityGradient du = velocity_gradient(W, g, k, j, i, vac, kap);
    const Real S2 = symmetric ? shear_rate2_symmetric(du) : shear_rate2_gradient(du);
    const Real G = compress_G(Phi, phimax(W(wC, k, j, i), mat.packing));
    const Real py = p_yield(Phi, G, mat);
    const Real T = relax_temperature(W(wT, k, j, i), dt, S2, G, py, Phi, mat);
    U(kPT, k, j, i) = Phi * T;
  });
}

// 0 <= phi <= Phi follows from the Phi update only where a cell's outflow stays below its content;
// HLL's diffusion can break that in a nearly empty cell receiving small-rich material (a 16x16 drum
// at t = 20 s: Phi = 6.6e-12, phi = 7.6e-12 at the top of the drum). Below Phi_vacuum the cell
// holds no material in the model's sense (u = T = 0): its phi is put back into [0, Phi]. The small
// mass this changes is below Phi_vacuum per cell; since a vacuum cell's c is its own phi/Phi (not 0,
// compute_primitives), its phi leaves with its mass and the clamp is hardly ever reached.
template <bool kSeg>
void FlowScene<kSeg>::clamp_small_in_vacuum(const Array4& U) const {
  if constexpr (kSeg) {
    const Real vac = setup_.Phi_vacuum;
    par_for("flow_clamp_small_in_vacuum", state_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      const Real Phi = U(kPhi, k, j, i);
      if (Phi < vac) U(kSmall, k, j, i) = clamp(U(kSmall, k, j, i), Real(0), max2(Phi, Real(0)));
    });
  }
}

template <bool kSeg>
void FlowScene<kSeg>::advance(Real dt) {
  if (shear_law()) compute_shear_rates();  // the step's start: its segregation speeds and remixing
  if (allspeed_) advance_implicit_pressure(dt);
  else advance_hyperbolic(dt);
  if (remixing_) {  // split: its own substeps on the step's end Phi and T (flow_remixing.hpp)
    ScopedPhase phase("remixing");
    const int n = remixing_->substeps(state_.U, dt, gamma_);
    for (int s = 0; s < n; ++s) {
      remixing_->substep(state_.U, dt / n, gamma_);
      fill(state_.U);
    }
    stats_.remixing_substeps = n;
  }
  if (setup_.local_sources) {
    ScopedPhase phase("local_sources");
    local_sources(dt);
    fill(state_.U);
  }
  state_.time += dt;
  ++state_.step;
}

template <bool kSeg>
void FlowScene<kSeg>::advance_implicit_pressure(Real dt) {
  FlowAllSpeedStep<kSeg>& as = *allspeed_;
  const Array4 U = state_.U;
  update_primitives();
  as.prepare_pressure(W_);
  as.classify_faces(W_, as.pressure(), 0, dt);
  as.face_accelerations(W_, as.pressure(), 0);  // A^n
  as.segregation_speeds(W_, gamma_);
  if (!viscous_) {
    as.add_cell_acceleration(W_, U, dt, allspeed::FaceSet::Explicit);
    fill(U);
  } else {
    ScopedPhase phase("implicit_viscous");
    as.add_cell_acceleration(W_, U, dt, allspeed::FaceSet::All);  // the viscous solve sees it all
    fill(U);
    update_primitives();
    const auto st = viscous_->solve(U, W_, dt);
    stats_.viscous_iterations = st.viscous_iterations;
    stats_.viscous_residual = st.viscous_residual;
    stats_.conduction_iterations = st.conduction_iterations;
    stats_.conduction_residual = st.conduction_residual;
    // The pressure solve's part out again (W_ still holds Phi^n: the same faces as before the solve).
    as.add_cell_acceleration(W_, U, -dt, allspeed::FaceSet::Implicit);
    fill(U);
  }
  {
    ScopedPhase phase("implicit_pressure");
    update_primitives();
    as.explicit_mass_flux(W_, dt);
    const PressureStepStats ps = as.solve_pressure(W_, dt);
    stats_.pressure_newton_iterations = ps.newton_iterations;
    stats_.pressure_cg_iterations = ps.cg_iterations;
    stats_.pressure_residual = ps.residual;
    as.face_accelerations(W_, as.pressure(), 0);  // A^{n+1}
    as.conservative_update(W_, U, dt);
    if constexpr (kSeg) {
      fill(U);  // the substeps' MUSCL stencils read the ghosts
      const int n = as.segregation_substeps(U, dt);
      stats_.segregation_substeps = n;
      for (int s = 0; s < n; ++s) {
        as.segregation_substep(U, dt / n);
        fill(U);
      }
    }
    // Small cut cells: state redistribution, as after each explicit stage (a convex average: the
    // bounds hold; redistributing the update alone left an empty small cell at -4e-9).
    if (srd_) srd_->apply(U, NV);
    clamp_small_in_vacuum(U);
    fill(U);
  }
}

template <bool kSeg>
void FlowScene<kSeg>::advance_hyperbolic(Real dt) {
  {
    ScopedPhase phase("hyperbolic");
    auto L = [&](const Array4& U, const Array4& dUdt) { rhs(U, dUdt); };
    auto F = [&](const Array4& U) {
      if (srd_) srd_->apply(U, NV);  // small cut cells: a conservative, bound-keeping convex average
      clamp_small_in_vacuum(U);  // no-op without segregation
      fill(U);
    };
    ssp_rk2(state_.grid, NV, dt, state_.U, U0_, dUdt_, L, F);
  }
  if (viscous_) {
    ScopedPhase phase("implicit_viscous");
    update_primitives();
    const auto st = viscous_->solve(state_.U, W_, dt);
    stats_.viscous_iterations = st.viscous_iterations;
    stats_.viscous_residual = st.viscous_residual;
    stats_.conduction_iterations = st.conduction_iterations;
    stats_.conduction_residual = st.conduction_residual;
    fill(state_.U);
  }
}

template class FlowScene<false>;
template class FlowScene<true>;

}  // namespace gf
