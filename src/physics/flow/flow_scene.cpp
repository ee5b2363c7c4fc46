#include "physics/flow/flow_scene.hpp"

#include <array>
#include <utility>

#include "core/errors.hpp"
#include "io/text_format.hpp"
#include "physics/state_check.hpp"
#include "core/phase_timer.hpp"
#include "kernels/temperature_relaxation.hpp"
#include "physics/flow/flow_allspeed.hpp"
#include "physics/flow/flow_hyperbolic.hpp"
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

namespace {

// A RateExtrapolation's two rates as memory fields "<name>_rate_last", "<name>_rate_before" and its
// count "<name>_rates_known".
std::array<std::pair<const char*, Array4>, 2> rate_fields(const RateExtrapolation& r) {
  return {{{"_rate_last", r.last_rate()}, {"_rate_before", r.rate_before()}}};
}

void save_rates(const Grid& g, const std::string& name, const RateExtrapolation& r, SolverMemory& m) {
  const int nc = r.last_rate().extent_int(0);
  for (const auto& [suffix, rate] : rate_fields(r)) {
    io::FieldData f{name + suffix, nc, {}};
    for (int c = 0; c < nc; ++c) {
      const std::vector<double> v = interior_to_host(g, rate, c);
      f.data.insert(f.data.end(), v.begin(), v.end());
    }
    m.fields.push_back(std::move(f));
  }
  m.numbers.emplace_back(name + "_rates_known", double(r.known()));
}

void load_rates(const Grid& g, const std::string& name, const SolverMemory& m, RateExtrapolation& r) {
  const int nc = r.last_rate().extent_int(0);
  const size_t cells = size_t(g.cells());
  double known = -1;
  for (const auto& [n, v] : m.numbers)
    if (n == name + "_rates_known") known = v;
  if (known < 0) throw InputError("solver memory: '" + name + "_rates_known' missing");
  for (const auto& [suffix, rate] : rate_fields(r)) {
    const io::FieldData* f = nullptr;
    for (const io::FieldData& x : m.fields)
      if (x.name == name + suffix) f = &x;
    if (!f || f->ncomp != nc || f->data.size() != nc * cells)
      throw InputError("solver memory: field '" + name + suffix + "' missing or of the wrong size");
    for (int c = 0; c < nc; ++c)
      host_to_interior(g, std::vector<double>(f->data.begin() + c * cells, f->data.begin() + (c + 1) * cells), rate, c);
  }
  r.set_known(int(known));
}

}  // namespace

template <bool kSeg>
SolverMemory FlowScene<kSeg>::solver_memory() const {
  SolverMemory m;
  if (allspeed_ && allspeed_->pressure_known()) {  // the carried pressure and the T it holds
    const Array4 P = allspeed_->pressure();
    io::FieldData f{"implicit_pressure", 2, {}};
    for (int c = 0; c < 2; ++c) {
      const std::vector<double> v = interior_to_host(state_.grid, P, c);
      f.data.insert(f.data.end(), v.begin(), v.end());
    }
    m.fields.push_back(std::move(f));
  }
  if (viscous_ && setup_.extrapolate_guess) {
    save_rates(state_.grid, "viscous", viscous_->velocity_rates(), m);
    save_rates(state_.grid, "conduction", viscous_->temperature_rates(), m);
  }
  return m;
}

template <bool kSeg>
void FlowScene<kSeg>::restore_solver_memory(const SolverMemory& m) {
  if (allspeed_) {
    for (const io::FieldData& f : m.fields) {
      if (f.name != "implicit_pressure") continue;
      const size_t cells = size_t(state_.grid.cells());
      if (f.ncomp != 2 || f.data.size() != 2 * cells)
        throw InputError("solver memory: field 'implicit_pressure' of the wrong size");
      for (int c = 0; c < 2; ++c)
        host_to_interior(state_.grid, std::vector<double>(f.data.begin() + c * cells, f.data.begin() + (c + 1) * cells),
                         allspeed_->pressure(), c);
      allspeed_->fill_pressure_ghosts();
      allspeed_->set_pressure_known();
    }
  }
  if (!viscous_ || !setup_.extrapolate_guess || (m.fields.empty() && m.numbers.empty())) return;
  load_rates(state_.grid, "viscous", m, viscous_->velocity_rates());
  load_rates(state_.grid, "conduction", m, viscous_->temperature_rates());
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
Real FlowScene<kSeg>::stable_dt() const {
  update_primitives();
  if (allspeed_) return allspeed_->stable_dt(W_);
  const Array4 W = W_;
  const Grid g = state_.grid;
  const Material mat = setup_.material;
  const Real S0 = kSeg ? setup_.S0 : Real(0);
  const Real gabs = kmath::sqrt(sqr(setup_.gravity[0]) + sqr(setup_.gravity[1]));
  // Cut cells below half a cell are stabilised by state redistribution, not by the time step.
  const bool drum = setup_.drum;
  const Array3 kap = eb_.kappa;
  Real rate = 0;
  par_reduce("flow_stable_dt", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    if (drum && kap(k, j, i) < Real(0.5)) return;
    const Real cs = safe_sqrt(sound_speed2(W(wPhi, k, j, i), W(wT, k, j, i), W(wC, k, j, i), mat));
    const Real q = S0 * safe_sqrt(W(wT, k, j, i)) * gabs;  // fastest segregation wave
    // A direction with a single cell has no flux differences (its ghosts copy it): no limit from it.
    const Real rx = g.nx > 1 ? (kmath::fabs(W(wUx, k, j, i)) + cs + q) / g.dx : Real(0);
    const Real ry = g.ny > 1 ? (kmath::fabs(W(wUy, k, j, i)) + cs + q) / g.dy : Real(0);
    const Real ri = rx + ry;
    r = max2(r, ri);
  }, Kokkos::Max<Real>(rate));
  // Gravity accelerates the flow during the step: a pressureless bed at rest (T = 0, Phi <= Phi0) has no
  // wave speed at all, and without this term its first step would be unbounded. Choose dt so that
  // dt (rate + dt a) = cfl, a = sum_d |g_d| / h_d: the CFL number still holds for the speed |u| + |g| dt
  // reached at the end of the step. For g = 0 this is cfl / rate.
  const Real a = (g.nx > 1 ? kmath::fabs(setup_.gravity[0]) / g.dx : Real(0)) +
                 (g.ny > 1 ? kmath::fabs(setup_.gravity[1]) / g.dy : Real(0));
  const Real rate_eff = Real(0.5) * (rate + kmath::sqrt(rate * rate + 4 * setup_.cfl * a));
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
// mass this changes is below Phi_vacuum per cell, 1e-10 of a full cell.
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
  if (allspeed_) advance_implicit_pressure(dt);
  else advance_hyperbolic(dt);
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
  as.segregation_speeds(W_);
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

template <bool kSeg>
Real FlowScene<kSeg>::max_speed() const {
  update_primitives();
  const Array4 W = W_;
  Real m = 0;
  const bool drum = setup_.drum;
  const Array3 kap = eb_.kappa;
  par_reduce("flow_max_speed", state_.grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    if (drum && kap(k, j, i) <= 0) return;
    r = max2(r, kmath::sqrt(sqr(W(wUx, k, j, i)) + sqr(W(wUy, k, j, i))));
  }, Kokkos::Max<Real>(m));
  return m;
}

template <bool kSeg>
Diagnostics FlowScene<kSeg>::diagnostics() const {
  const Array4 U = state_.U;
  const Grid& g = state_.grid;
  const Real V = g.cell_volume();
  const Real vac = setup_.Phi_vacuum;
  // Cell volumes are kappa V with a drum, V without.
  const bool drum = setup_.drum;
  const Array3 kap = eb_.kappa;
  Diagnostics d;
  d.total_mass = V * sum_over("flow_mass", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
    return (drum ? kap(k, j, i) : Real(1)) * U(kPhi, k, j, i);
  });
  if constexpr (kSeg)
    d.total_small = V * sum_over("flow_small_mass", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
      return (drum ? kap(k, j, i) : Real(1)) * U(kSmall, k, j, i);
    });
  d.kinetic_energy = V * sum_over("flow_kinetic_energy", g.interior(), KOKKOS_LAMBDA(int k, int j, int i) {
    const Real Phi = U(kPhi, k, j, i);
    const Real w = drum ? kap(k, j, i) : Real(1);
    return Phi > vac ? w * Real(0.5) * (sqr(U(kMx, k, j, i)) + sqr(U(kMy, k, j, i))) / Phi : Real(0);
  });
  Real Tmax = 0;
  par_reduce("flow_max_T", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    const Real Phi = U(kPhi, k, j, i);
    r = max2(r, Phi > vac ? U(kPT, k, j, i) / Phi : Real(0));
  }, Kokkos::Max<Real>(Tmax));
  d.max_T = Tmax;
  return d;
}

template <bool kSeg>
std::vector<io::FieldData> FlowScene<kSeg>::output_fields() const {
  update_primitives();
  const Grid& g = state_.grid;
  const Material mat = setup_.material;
  const Array4 W = W_;
  Array3 pm("flow_Phimax", g.nk(), g.nj(), g.ni());
  par_for("flow_output_phimax", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    pm(k, j, i) = phimax(W(wC, k, j, i), mat.packing);
  });
  std::vector<io::FieldData> out;
  std::vector<double> ux = interior_to_host(g, W, wUx), uy = interior_to_host(g, W, wUy);
  std::vector<double> u(ux);
  u.insert(u.end(), uy.begin(), uy.end());
  out.push_back({"Phi", 1, interior_to_host(g, W, wPhi)});
  if constexpr (kSeg) {
    out.push_back({"phi", 1, interior_to_host(g, state_.U, kSmall)});
    out.push_back({"c", 1, interior_to_host(g, W, wC)});
  }
  out.push_back({"u", 2, std::move(u)});
  out.push_back({"T", 1, interior_to_host(g, W, wT)});
  out.push_back({"p", 1, interior_to_host(g, W, wP)});
  out.push_back({"Phimax", 1, interior_to_host(g, pm)});
  if (setup_.drum) out.push_back({"volume_fraction", 1, interior_to_host(g, eb_.kappa)});
  return out;
}

template <bool kSeg>
std::vector<std::string> FlowScene<kSeg>::extra_columns() const {
  std::vector<std::string> c = {"viscous_iterations", "viscous_residual", "conduction_iterations",
                                "conduction_residual"};
  if (allspeed_) c.insert(c.end(), {"pressure_newton_iterations", "pressure_cg_iterations", "pressure_residual"});
  if (allspeed_ && kSeg) c.push_back("segregation_substeps");
  if constexpr (kSeg) c.push_back("segregation_index");
  return c;
}

template <bool kSeg>
std::vector<double> FlowScene<kSeg>::extra_values() const {
  std::vector<double> v = {double(stats_.viscous_iterations), stats_.viscous_residual,
                           double(stats_.conduction_iterations), stats_.conduction_residual};
  if (allspeed_)
    v.insert(v.end(), {double(stats_.pressure_newton_iterations), double(stats_.pressure_cg_iterations),
                       stats_.pressure_residual});
  if (allspeed_ && kSeg) v.push_back(double(stats_.segregation_substeps));
  if constexpr (kSeg) v.push_back(segregation_index());
  return v;
}

// Mass-weighted standard deviation of c over the bed (Phi > 0.3: the dilute cloud above is not
// bed), divided by its value sqrt(cm (1 - cm)) when every cell is pure: 0 mixed, 1 segregated.
template <bool kSeg>
double FlowScene<kSeg>::segregation_index() const {
  if constexpr (!kSeg) {
    return 0;
  } else {
    const Array4 U = state_.U;
    const bool drum = setup_.drum;
    const Array3 kap = eb_.kappa;
    const Box in = state_.grid.interior();
    const auto weight = KOKKOS_LAMBDA(int k, int j, int i) {
      const Real Phi = U(kPhi, k, j, i);
      return Phi > Real(0.3) ? (drum ? kap(k, j, i) : Real(1)) * Phi : Real(0);
    };
    const double w = sum_over("flow_bed_mass", in, weight);
    const double wc = sum_over("flow_bed_small_mass", in, KOKKOS_LAMBDA(int k, int j, int i) {
      return weight(k, j, i) > 0 ? weight(k, j, i) * U(kSmall, k, j, i) / U(kPhi, k, j, i) : Real(0);
    });
    const double wcc = sum_over("flow_bed_small_moment", in, KOKKOS_LAMBDA(int k, int j, int i) {
      return weight(k, j, i) > 0 ? weight(k, j, i) * sqr(U(kSmall, k, j, i) / U(kPhi, k, j, i)) : Real(0);
    });
    if (!(w > 0)) return 0;
    const double cm = wc / w, pure = cm * (1 - cm);
    return pure > 0 ? std::sqrt(std::fmax(wcc / w - cm * cm, 0.0) / pure) : 0.0;
  }
}

template <bool kSeg>
std::optional<ErrorNorms> FlowScene<kSeg>::error_vs_exact() const {
  if (!exact_error_) return std::nullopt;
  return exact_error_(*this);
}

template <bool kSeg>
std::optional<std::string> FlowScene<kSeg>::check_state() const {
  const Array4 U = state_.U;
  const Material mat = setup_.material;
  const Real tol = 1e-12;  // relative: round-off of the updates, far below any physical change
  const auto bad = KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = U(kPhi, k, j, i);
    Real c = 0;
    if constexpr (kSeg) c = Phi > 0 ? U(kSmall, k, j, i) / Phi : Real(0);
    bool ok = Phi >= -tol && Phi < phimax(clamp(c, Real(0), Real(1)), mat.packing) && U(kPT, k, j, i) >= -tol * Phi;
    if constexpr (kSeg) ok = ok && U(kSmall, k, j, i) >= -tol && U(kSmall, k, j, i) <= Phi * (1 + tol) + tol;
    return !ok;
  };
  const auto cell = first_cell_where("flow_check_bounds", state_.grid, bad);
  if (!cell) return std::nullopt;
  return std::string("bounds 0 <= Phi < Phimax(c), T >= 0") + (kSeg ? ", 0 <= phi <= Phi" : "") +
         " violated (tolerance " + io::format_double(tol) + ") in " + describe_cell(state_, *cell);
}

template class FlowScene<false>;
template class FlowScene<true>;

}  // namespace gf
