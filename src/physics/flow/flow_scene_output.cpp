// What a flow scene reports and keeps: the solver memory that checkpoints carry, diagnostics and
// history columns, output fields, the bounds check. The stepping is in flow_scene.cpp.
#include <array>
#include <cmath>
#include <utility>

#include "core/errors.hpp"
#include "io/text_format.hpp"
#include "physics/flow/flow_allspeed.hpp"
#include "physics/flow/flow_remixing.hpp"
#include "physics/flow/flow_scene.hpp"
#include "physics/flow/flow_viscous.hpp"
#include "physics/state_check.hpp"

namespace gf {

using namespace flow;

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
  if (shear_law()) {  // the shear rate the next step segregates with (shear-rate law only)
    compute_shear_rates();
    out.push_back({"shear_rate", 1, interior_to_host(g, gamma_, 0)});
  }
  return out;
}

template <bool kSeg>
std::vector<std::string> FlowScene<kSeg>::extra_columns() const {
  std::vector<std::string> c = {"viscous_iterations", "viscous_residual", "conduction_iterations",
                                "conduction_residual"};
  if (allspeed_) c.insert(c.end(), {"pressure_newton_iterations", "pressure_cg_iterations", "pressure_residual"});
  if (allspeed_ && kSeg) c.push_back("segregation_substeps");
  if (remixing_) c.push_back("remixing_substeps");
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
  if (remixing_) v.push_back(double(stats_.remixing_substeps));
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

// The class itself is instantiated in flow_scene.cpp, with the members defined there; these are
// the members defined here, for both scenes.
#define GF_FLOW_SCENE_OUTPUT_MEMBERS(kSeg) \
  template SolverMemory FlowScene<kSeg>::solver_memory() const; \
  template void FlowScene<kSeg>::restore_solver_memory(const SolverMemory& m); \
  template Real FlowScene<kSeg>::max_speed() const; \
  template Diagnostics FlowScene<kSeg>::diagnostics() const; \
  template std::vector<io::FieldData> FlowScene<kSeg>::output_fields() const; \
  template std::vector<std::string> FlowScene<kSeg>::extra_columns() const; \
  template std::vector<double> FlowScene<kSeg>::extra_values() const; \
  template double FlowScene<kSeg>::segregation_index() const; \
  template std::optional<ErrorNorms> FlowScene<kSeg>::error_vs_exact() const; \
  template std::optional<std::string> FlowScene<kSeg>::check_state() const;
GF_FLOW_SCENE_OUTPUT_MEMBERS(false)
GF_FLOW_SCENE_OUTPUT_MEMBERS(true)
#undef GF_FLOW_SCENE_OUTPUT_MEMBERS

}  // namespace gf
