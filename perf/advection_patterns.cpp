#include "perf/advection_patterns.hpp"

#include "mesh/boundary.hpp"

namespace gf::bench {

// Compulsory traffic per interior cell (8-byte reals, 2 components, ghosts ~ 0 at these sizes):
//   fused patterns (a, c, d, rows): read U 16 + write dUdt 16                              =  32
//   split (b): read U 16, write fx 16 and fy 16, read fx 16 and fy 16, write dUdt 16       =  96
double pattern_bytes_per_cell(LoopPattern p) { return p == LoopPattern::Split ? 96.0 : 32.0; }

const char* pattern_name(LoopPattern p) {
  switch (p) {
    case LoopPattern::FusedMDRange: return "fused_mdrange";
    case LoopPattern::Split: return "split_face_arrays";
    case LoopPattern::TeamRows: return "team_rows";
    case LoopPattern::TeamRowsScratch: return "team_rows_scratch";
    case LoopPattern::TeamStripScratch: return "team_strip_scratch";
    case LoopPattern::FlatRange: return "flat_range";
    case LoopPattern::RowsRange: return "rows_range";
  }
  return "?";
}

namespace {

using TeamPolicy = Kokkos::TeamPolicy<ExecSpace, Kokkos::IndexType<int>>;
using Member = TeamPolicy::member_type;
using ScratchRows =
    Kokkos::View<Real**, Kokkos::LayoutRight, ExecSpace::scratch_memory_space, Kokkos::MemoryTraits<Kokkos::Unmanaged>>;

// Rows above 48 KB per team go to level-1 scratch (GPU shared memory is ~48 KB).
int scratch_level(size_t bytes) { return bytes > 48 * 1024 ? 1 : 0; }

// The 2D body of flux_divergence's cell loop, operation for operation: x faces, then y faces added.
KOKKOS_INLINE_FUNCTION void cell_dudt(const AdvectionFaceFlux& f, int k, int j, int i, Real ihx, Real ihy,
                                      Real acc[2]) {
  FluxVec<2> lo = f(0, k, j, i), hi = f(0, k, j, i + 1);
  for (int v = 0; v < 2; ++v) acc[v] = (lo.v[v] - hi.v[v]) * ihx;
  lo = f(1, k, j, i);
  hi = f(1, k, j + 1, i);
  for (int v = 0; v < 2; ++v) acc[v] += (lo.v[v] - hi.v[v]) * ihy;
}

}  // namespace

Array4 make_advection_state(const Grid& grid) {
  Array4 U("advection_state", 2, grid.nk(), grid.nj(), grid.ni());
  const Grid g = grid;
  const Real kx = 2 * 3.14159265358979323846, ky = kx;
  par_for("bench_advection_init", grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real x = g.xc(i), y = g.yc(j);
    U(0, k, j, i) = Real(0.5) + Real(0.1) * kmath::sin(kx * x) * kmath::sin(ky * y);
    U(1, k, j, i) = Real(0.2) + Real(0.1) * kmath::cos(kx * x) * kmath::cos(ky * y);
  });
  StateLayout layout;
  layout.add_scalar("Phi");
  layout.add_scalar("phi");
  fill_ghosts(grid, Boundaries{}, mirror_parity(layout), U);
  Kokkos::fence();
  return U;
}

AdvectionDivergence::AdvectionDivergence(const Grid& grid, Real ux, Real uy, Limiter lim)
    : grid_(grid), ux_(ux), uy_(uy), lim_(lim) {
  faces_ = make_face_flux_arrays<2, false>("bench_faces", grid);
}

void AdvectionDivergence::run(LoopPattern pattern, const Array4& U, const Array4& dUdt) const {
  switch (pattern) {
    case LoopPattern::FusedMDRange: fused(U, dUdt); break;
    case LoopPattern::Split: split(U, dUdt); break;
    case LoopPattern::TeamRows: team_rows(U, dUdt); break;
    case LoopPattern::TeamRowsScratch: team_rows_scratch(U, dUdt); break;
    case LoopPattern::TeamStripScratch: team_strip_scratch(U, dUdt); break;
    case LoopPattern::FlatRange: flat_range(U, dUdt); break;
    case LoopPattern::RowsRange: rows_range(U, dUdt); break;
  }
}

void AdvectionDivergence::fused(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  par_for("bench_fused_mdrange", grid_.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real acc[2];
    cell_dudt(f, k, j, i, ihx, ihy, acc);
    for (int v = 0; v < 2; ++v) dUdt(v, k, j, i) = acc[v];
  });
}

void AdvectionDivergence::split(const Array4& U, const Array4& dUdt) const {
  flux_divergence<2>("bench_split_face_arrays", grid_, face_flux(U), faces_, dUdt);
}

void AdvectionDivergence::team_rows(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Box in = grid_.interior();
  const int ny = grid_.ny;
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  Kokkos::parallel_for("bench_team_rows", TeamPolicy((in.ku - in.kl) * ny, Kokkos::AUTO),
                       KOKKOS_LAMBDA(const Member& m) {
                         const int k = in.kl + m.league_rank() / ny, j = in.jl + m.league_rank() % ny;
                         Kokkos::parallel_for(Kokkos::TeamVectorRange(m, in.il, in.iu), [&](const int i) {
                           Real acc[2];
                           cell_dudt(f, k, j, i, ihx, ihy, acc);
                           for (int v = 0; v < 2; ++v) dUdt(v, k, j, i) = acc[v];
                         });
                       });
}

void AdvectionDivergence::team_rows_scratch(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Box in = grid_.interior();
  const int nx = grid_.nx, ny = grid_.ny;
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  const size_t bytes = ScratchRows::shmem_size(2, nx + 1);
  const int level = scratch_level(bytes);
  TeamPolicy policy((in.ku - in.kl) * ny, Kokkos::AUTO);
  Kokkos::parallel_for("bench_team_rows_scratch", policy.set_scratch_size(level, Kokkos::PerTeam(bytes)),
                       KOKKOS_LAMBDA(const Member& m) {
                         const int k = in.kl + m.league_rank() / ny, j = in.jl + m.league_rank() % ny;
                         ScratchRows fx(m.team_scratch(level), 2, nx + 1);
                         Kokkos::parallel_for(Kokkos::TeamVectorRange(m, 0, nx + 1), [&](const int n) {
                           const FluxVec<2> q = f(0, k, j, in.il + n);
                           for (int v = 0; v < 2; ++v) fx(v, n) = q.v[v];
                         });
                         m.team_barrier();
                         Kokkos::parallel_for(Kokkos::TeamVectorRange(m, 0, nx), [&](const int n) {
                           const int i = in.il + n;
                           const FluxVec<2> lo = f(1, k, j, i), hi = f(1, k, j + 1, i);
                           for (int v = 0; v < 2; ++v) {
                             Real acc = (fx(v, n) - fx(v, n + 1)) * ihx;
                             acc += (lo.v[v] - hi.v[v]) * ihy;
                             dUdt(v, k, j, i) = acc;
                           }
                         });
                       });
}

// Each team walks a strip of kStripRows rows upwards: the y flux through a row's top face is kept
// in scratch as the next row's bottom face, so every face is evaluated once without face arrays.
void AdvectionDivergence::team_strip_scratch(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Box in = grid_.interior();
  const int nx = grid_.nx, ny = grid_.ny, rows = kStripRows;
  const int strips = (ny + rows - 1) / rows;
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  const size_t bytes = ScratchRows::shmem_size(2, nx + 1) + ScratchRows::shmem_size(2, nx);
  const int level = scratch_level(bytes);
  TeamPolicy policy((in.ku - in.kl) * strips, Kokkos::AUTO);
  Kokkos::parallel_for(
      "bench_team_strip_scratch", policy.set_scratch_size(level, Kokkos::PerTeam(bytes)),
      KOKKOS_LAMBDA(const Member& m) {
        const int k = in.kl + m.league_rank() / strips;
        const int j0 = in.jl + (m.league_rank() % strips) * rows;
        const int j1 = j0 + rows < in.ju ? j0 + rows : in.ju;
        ScratchRows fx(m.team_scratch(level), 2, nx + 1);
        ScratchRows fy(m.team_scratch(level), 2, nx);
        Kokkos::parallel_for(Kokkos::TeamVectorRange(m, 0, nx), [&](const int n) {
          const FluxVec<2> q = f(1, k, j0, in.il + n);
          for (int v = 0; v < 2; ++v) fy(v, n) = q.v[v];
        });
        for (int j = j0; j < j1; ++j) {
          Kokkos::parallel_for(Kokkos::TeamVectorRange(m, 0, nx + 1), [&](const int n) {
            const FluxVec<2> q = f(0, k, j, in.il + n);
            for (int v = 0; v < 2; ++v) fx(v, n) = q.v[v];
          });
          m.team_barrier();
          Kokkos::parallel_for(Kokkos::TeamVectorRange(m, 0, nx), [&](const int n) {
            const int i = in.il + n;
            const FluxVec<2> hi = f(1, k, j + 1, i);
            for (int v = 0; v < 2; ++v) {
              Real acc = (fx(v, n) - fx(v, n + 1)) * ihx;
              acc += (fy(v, n) - hi.v[v]) * ihy;
              dUdt(v, k, j, i) = acc;
              fy(v, n) = hi.v[v];  // only this n reads or writes fy(., n)
            }
          });
          m.team_barrier();
        }
      });
}

void AdvectionDivergence::flat_range(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Box in = grid_.interior();
  const int nx = grid_.nx, ny = grid_.ny;
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  Kokkos::parallel_for("bench_flat_range",
                       Kokkos::RangePolicy<ExecSpace, Kokkos::IndexType<int>>(0, in.size()),
                       KOKKOS_LAMBDA(const int c) {
                         const int i = in.il + c % nx, row = c / nx;
                         const int j = in.jl + row % ny, k = in.kl + row / ny;
                         Real acc[2];
                         cell_dudt(f, k, j, i, ihx, ihy, acc);
                         for (int v = 0; v < 2; ++v) dUdt(v, k, j, i) = acc[v];
                       });
}

void AdvectionDivergence::rows_range(const Array4& U, const Array4& dUdt) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Box in = grid_.interior();
  const int ny = grid_.ny;
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  Kokkos::parallel_for("bench_rows_range",
                       Kokkos::RangePolicy<ExecSpace, Kokkos::IndexType<int>>(0, (in.ku - in.kl) * ny),
                       KOKKOS_LAMBDA(const int row) {
                         const int k = in.kl + row / ny, j = in.jl + row % ny;
                         for (int i = in.il; i < in.iu; ++i) {
                           Real acc[2];
                           cell_dudt(f, k, j, i, ihx, ihy, acc);
                           for (int v = 0; v < 2; ++v) dUdt(v, k, j, i) = acc[v];
                         }
                       });
}

void AdvectionDivergence::fused_stage(const Array4& U, const Array4& U0, Real a, Real b, Real dt,
                                      const Array4& Unew) const {
  const AdvectionFaceFlux f = face_flux(U);
  const Real ihx = 1 / grid_.dx, ihy = 1 / grid_.dy;
  par_for("bench_fused_stage", grid_.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Real acc[2];
    cell_dudt(f, k, j, i, ihx, ihy, acc);
    // rk_combine's expression with dUdt(v, k, j, i) replaced by the register value.
    for (int v = 0; v < 2; ++v) Unew(v, k, j, i) = a * U0(v, k, j, i) + b * (U(v, k, j, i) + dt * acc[v]);
  });
}

}  // namespace gf::bench
