#pragma once
// Types and loop wrappers shared by every kernel launch. The loop pattern is chosen here, once
// (perf/ measures the alternatives), so kernels in src/ never spell a policy themselves.
#include <Kokkos_Core.hpp>

#include "kernels/math.hpp"

namespace gf {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using MemSpace = ExecSpace::memory_space;
using HostSpace = Kokkos::HostSpace;

// Fields are (component, k, j, i) with i fastest: coalesced along x on GPUs, unit stride on CPUs.
// 2D runs have nk = 1; the layout and every loop already carry k for 3D.
using Array1 = Kokkos::View<Real*, Kokkos::LayoutRight, MemSpace>;
using Array3 = Kokkos::View<Real***, Kokkos::LayoutRight, MemSpace>;
using Array4 = Kokkos::View<Real****, Kokkos::LayoutRight, MemSpace>;
using IArray3 = Kokkos::View<int***, Kokkos::LayoutRight, MemSpace>;

// Half-open index box [lo, hi) in (k, j, i).
struct Box {
  int kl, ku, jl, ju, il, iu;
  int size() const { return (ku - kl) * (ju - jl) * (iu - il); }
};

template <class F>
inline void par_for(const char* label, const Box& b, const F& f) {
  using Policy = Kokkos::MDRangePolicy<ExecSpace, Kokkos::Rank<3>, Kokkos::IndexType<int>>;
  Kokkos::parallel_for(label, Policy({b.kl, b.jl, b.il}, {b.ku, b.ju, b.iu}), f);
}

template <class F, class Reducer>
inline void par_reduce(const char* label, const Box& b, const F& f, const Reducer& r) {
  using Policy = Kokkos::MDRangePolicy<ExecSpace, Kokkos::Rank<3>, Kokkos::IndexType<int>>;
  Kokkos::parallel_reduce(label, Policy({b.kl, b.jl, b.il}, {b.ku, b.ju, b.iu}), f, r);
}

// Sum over a box of f(k, j, i).
template <class F>
inline Real sum_over(const char* label, const Box& b, const F& f) {
  Real s = 0;
  par_reduce(label, b, KOKKOS_LAMBDA(const int k, const int j, const int i, Real& acc) { acc += f(k, j, i); },
             Kokkos::Sum<Real>(s));
  return s;
}

}  // namespace gf
