#include "physics/advection_scene.hpp"

#include "core/phase_timer.hpp"
#include "physics/advection_face_flux.hpp"
#include "io/text_format.hpp"
#include "physics/state_check.hpp"
#include "physics/ssp_rk.hpp"

namespace gf {

namespace {
constexpr Real kPi = 3.14159265358979323846;

// Cell averages of sin(k x) and cos(k x) over [a, a + h].
KOKKOS_INLINE_FUNCTION Real avg_sin(Real k, Real a, Real h) { return (kmath::cos(k * a) - kmath::cos(k * (a + h))) / (k * h); }
KOKKOS_INLINE_FUNCTION Real avg_cos(Real k, Real a, Real h) { return (kmath::sin(k * (a + h)) - kmath::sin(k * a)) / (k * h); }
}  // namespace

AdvectionScene::AdvectionScene(const AdvectionSetup& setup) : setup_(setup) {
  StateLayout layout;
  layout.add_scalar("Phi");
  layout.add_scalar("phi");
  state_ = make_state(setup.grid, layout);
  parity_ = mirror_parity(layout);
  U0_ = Array4("U0", layout.nvar(), setup.grid.nk(), setup.grid.nj(), setup.grid.ni());
  dUdt_ = Array4("dUdt", layout.nvar(), setup.grid.nk(), setup.grid.nj(), setup.grid.ni());
  face_flux_ = make_face_flux_arrays<2, false>("advection_face_flux", setup.grid);
  fill_exact(state_.U, 0);
  fill_ghosts(state_.grid, bc_, parity_, state_.U);
}

void AdvectionScene::fill_exact(const Array4& U, Real t) const {
  const Grid g = setup_.grid;
  const Real kx = 2 * kPi * setup_.waves_x / (g.nx * g.dx), ky = 2 * kPi * setup_.waves_y / (g.ny * g.dy);
  const Real sx = setup_.ux * t, sy = setup_.uy * t;
  const Real Pm = setup_.Phi_mean, Pa = setup_.Phi_amp, pm = setup_.phi_mean, pa = setup_.phi_amp;
  par_for("advection_exact", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real xa = g.xc(i) - Real(0.5) * g.dx - sx, ya = g.yc(j) - Real(0.5) * g.dy - sy;
    U(0, k, j, i) = Pm + Pa * avg_sin(kx, xa, g.dx) * avg_sin(ky, ya, g.dy);
    U(1, k, j, i) = pm + pa * avg_cos(kx, xa, g.dx) * avg_cos(ky, ya, g.dy);
  });
}

Real AdvectionScene::stable_dt() const {
  const Grid& g = setup_.grid;
  const Real rate = kmath::fabs(setup_.ux) / g.dx + kmath::fabs(setup_.uy) / g.dy;
  return rate > 0 ? setup_.cfl / rate : Real(1e30);
}

void AdvectionScene::rhs(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux face_flux{U, setup_.ux, setup_.uy, setup_.limiter};
  flux_divergence<2>("advection_flux_divergence", setup_.grid, face_flux, face_flux_, dUdt);
}

void AdvectionScene::advance(Real dt) {
  ScopedPhase phase("hyperbolic");
  auto fill = [&](const Array4& U) { fill_ghosts(state_.grid, bc_, parity_, U); };
  auto L = [&](const Array4& U, const Array4& dUdt) { rhs(U, dUdt); };
  ssp_rk2(state_.grid, state_.layout.nvar(), dt, state_.U, U0_, dUdt_, L, fill);
  state_.time += dt;
  ++state_.step;
}

Diagnostics AdvectionScene::diagnostics() const {
  const Array4 U = state_.U;
  const Real V = state_.grid.cell_volume();
  Diagnostics d;
  d.total_mass = V * sum_over("advection_mass", state_.grid.interior(), KOKKOS_LAMBDA(int k, int j, int i) { return U(0, k, j, i); });
  d.total_small = V * sum_over("advection_small_mass", state_.grid.interior(), KOKKOS_LAMBDA(int k, int j, int i) { return U(1, k, j, i); });
  const Real ke_per_mass = Real(0.5) * (setup_.ux * setup_.ux + setup_.uy * setup_.uy);
  d.kinetic_energy = ke_per_mass * d.total_mass;
  return d;
}

std::vector<io::FieldData> AdvectionScene::output_fields() const {
  const Grid& g = state_.grid;
  std::vector<io::FieldData> out;
  std::vector<double> Phi = interior_to_host(g, state_.U, 0), phi = interior_to_host(g, state_.U, 1);
  std::vector<double> c(Phi.size()), u(2 * Phi.size());
  for (size_t n = 0; n < Phi.size(); ++n) {
    c[n] = Phi[n] > 0 ? phi[n] / Phi[n] : 0.0;
    u[n] = setup_.ux;
    u[Phi.size() + n] = setup_.uy;
  }
  out.push_back({"Phi", 1, std::move(Phi)});
  out.push_back({"phi", 1, std::move(phi)});
  out.push_back({"c", 1, std::move(c)});
  out.push_back({"u", 2, std::move(u)});
  return out;
}

std::vector<double> AdvectionScene::exact(int v, Real t) const {
  Array4 E("advection_exact", state_.layout.nvar(), state_.grid.nk(), state_.grid.nj(), state_.grid.ni());
  fill_exact(E, t);
  return interior_to_host(state_.grid, E, v);
}

Real AdvectionScene::l1_error(int v) const {
  return error_norms(interior_to_host(state_.grid, state_.U, v), exact(v, state_.time)).l1;
}

std::optional<ErrorNorms> AdvectionScene::error_vs_exact() const {
  return error_norms(interior_to_host(state_.grid, state_.U, 0), exact(0, state_.time));
}

}  // namespace gf

namespace gf {

std::optional<std::string> AdvectionScene::check_state() const {
  const Array4 U = state_.U;
  const Real tol = kBoundTolerance;
  const auto out_of_bounds = KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real Phi = U(0, k, j, i), phi = U(1, k, j, i);
    return !(Phi >= -tol && Phi <= 1 + tol && phi >= -tol && phi <= Phi + tol);
  };
  const auto cell = first_cell_where("advection_check_bounds", state_.grid, out_of_bounds);
  if (!cell) return std::nullopt;
  return "bound 0 <= phi <= Phi <= 1 violated by more than " + io::format_double(tol) + " in " +
         describe_cell(state_, *cell);
}

void AdvectionScene::refresh_ghosts() { fill_ghosts(state_.grid, bc_, parity_, state_.U); }

}  // namespace gf
