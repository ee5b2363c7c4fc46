#pragma once
// The loop-pattern study: one physics (the advection scene's MUSCL + upwind face flux of Phi and
// phi, the dUdt of physics/flux_divergence.hpp), several ways to loop over it. Every pattern does
// the same arithmetic in the same order, so results agree bit for bit (checked in checks.cpp).
// 2D only (nz = 1), like the scenes that exist.
#include <string>
#include <vector>

#include "kernels/advection.hpp"
#include "physics/flux_divergence.hpp"

namespace gf::bench {

// The scene's face flux (physics/advection_scene.cpp, AdvectionScene::rhs), as a functor so the
// perf code can drive it through every loop pattern.
struct AdvectionFaceFlux {
  Array4 U;
  Real u0, u1;
  Limiter lim;
  KOKKOS_INLINE_FUNCTION FluxVec<2> operator()(const int d, const int k, const int j, const int i, bool) const {
    const Real un = d == 0 ? u0 : (d == 1 ? u1 : Real(0));
    FluxVec<2> f;
    for (int v = 0; v < 2; ++v) {
      int k0 = k, j0 = j, i0 = i, k1 = k, j1 = j, i1 = i, k2 = k, j2 = j, i2 = i, k3 = k, j3 = j, i3 = i;
      step_along(d, -2, k0, j0, i0);
      step_along(d, -1, k1, j1, i1);
      step_along(d, 1, k3, j3, i3);
      const FaceStates q = muscl_face(U(v, k0, j0, i0), U(v, k1, j1, i1), U(v, k2, j2, i2), U(v, k3, j3, i3), lim);
      f.v[v] = upwind_flux(q, un);
    }
    return f;
  }
};

enum class LoopPattern : int {
  FusedMDRange = 0,      // (a) src/physics/flux_divergence.hpp as is: MDRange per cell, 4 faces per cell
  Split = 1,             // (b) face-flux arrays per direction (each face once), then divergence
  TeamRows = 2,          // (c) TeamPolicy over rows, TeamVectorRange over i, no scratch
  TeamRowsScratch = 3,   // (c) same, x-face fluxes of the row in a scratch row (each x face once)
  TeamStripScratch = 4,  // (c) team per strip of rows, x row and rolling y row in scratch (each face once)
  FlatRange = 5,         // (d) RangePolicy over cells, (k, j, i) from index arithmetic
  RowsRange = 6,         // RangePolicy over rows with a plain inner i loop (a CPU-style reference)
};
constexpr int kLoopPatterns = 7;
const char* pattern_name(LoopPattern p);

// Smooth periodic state (Phi, phi) on grid, ghosts filled.
Array4 make_advection_state(const Grid& grid);

// dUdt of the advection scene by any pattern. Owns the face arrays of the split pattern.
class AdvectionDivergence {
 public:
  static constexpr int kStripRows = 16;  // rows per team in TeamStripScratch

  AdvectionDivergence(const Grid& grid, Real ux, Real uy, Limiter lim);
  void run(LoopPattern pattern, const Array4& U, const Array4& dUdt) const;
  // One fused RK stage: Unew = a U0 + b (U + dt dUdt(U)) without storing dUdt (Unew != U).
  void fused_stage(const Array4& U, const Array4& U0, Real a, Real b, Real dt, const Array4& Unew) const;
  AdvectionFaceFlux face_flux(const Array4& U) const { return {U, ux_, uy_, lim_}; }

 private:
  void fused(const Array4& U, const Array4& dUdt) const;
  void split(const Array4& U, const Array4& dUdt) const;
  void team_rows(const Array4& U, const Array4& dUdt) const;
  void team_rows_scratch(const Array4& U, const Array4& dUdt) const;
  void team_strip_scratch(const Array4& U, const Array4& dUdt) const;
  void flat_range(const Array4& U, const Array4& dUdt) const;
  void rows_range(const Array4& U, const Array4& dUdt) const;
  Grid grid_;
  Real ux_, uy_;
  Limiter lim_;
  Array4 fx_, fy_;  // split: flux through face i-1/2 (fx) and j-1/2 (fy) stored at cell (k, j, i)
};

// Compulsory bytes per interior cell of each pattern (see the comment in advection_patterns.cpp).
double pattern_bytes_per_cell(LoopPattern p);

}  // namespace gf::bench
