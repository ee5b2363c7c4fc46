#pragma once
// Shared pieces of the flow scenes: the flow keys of the case file, FlowSetup from validated
// parameters, initial states from a per-cell rule, the once-per-run choice of the compiled feature set
// (segregation on or off), and errors of primitives against exact solutions.
#include <functional>
#include <memory>
#include <string>

#include "physics/flow/flow_scene.hpp"
#include "scenes/registry.hpp"

namespace gf {

void declare_flow(config::Schema& s);
FlowSetup flow_setup_from(const config::Params& p);
SceneDef flow_def(const std::string& name, const std::string& summary,
                  std::function<std::unique_ptr<Scene>(const config::Params&)> build);

// Primitive initial state (Phi, ux, uy, T, c) filled by a per-cell rule on the interior.
template <class Rule>
Array4 primitives_from(const Grid& g, const Rule& rule) {
  Array4 W("initial_primitives", 5, g.nk(), g.nj(), g.ni());
  par_for("flow_initial_state", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real w[5];
    rule(g.xc(i), g.yc(j), w);
    for (int v = 0; v < 5; ++v) W(v, k, j, i) = w[v];
  });
  return W;
}

// The scene is compiled with or without segregation; the choice is made once, here.
template <class Init>
std::unique_ptr<Scene> build_flow(const config::Params& p, const Init& init) {
  const FlowSetup f = flow_setup_from(p);
  if (f.segregation) {
    auto s = std::make_unique<FlowScene<true>>(f);
    init(p, *s);
    return s;
  }
  auto s = std::make_unique<FlowScene<false>>(f);
  init(p, *s);
  return s;
}

// L1 of (numerical - exact) over interior cells of primitive component v, relative to ref.
template <class Scene_, class Exact>
ErrorNorms primitive_error(const Scene_& s, int v, const Exact& exact, Real ref) {
  s.update_primitives();
  const Grid& g = s.state().grid;
  const std::vector<double> num = interior_to_host(g, s.primitives(), v);
  std::vector<double> ex(num.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) ex[size_t(j) * g.nx + i] = exact(g.x0 + (i + 0.5) * g.dx, g.y0 + (j + 0.5) * g.dy);
  ErrorNorms e = error_norms(num, ex);
  e.l1 /= ref;
  e.l2 /= ref;
  e.linf /= ref;
  return e;
}

}  // namespace gf
