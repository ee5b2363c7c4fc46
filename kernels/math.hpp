#pragma once
// One place for math inside kernels: Kokkos 3.4-3.6 keep the functions in Kokkos::Experimental,
// 3.7+ in Kokkos. Device code calls kmath::sqrt etc., never std::.
#include <Kokkos_Core.hpp>

#if KOKKOS_VERSION >= 30700
namespace kmath = Kokkos;
#else
namespace kmath = Kokkos::Experimental;
#endif

namespace gf {

using Real = double;

KOKKOS_INLINE_FUNCTION constexpr Real sqr(Real a) { return a * a; }
KOKKOS_INLINE_FUNCTION constexpr Real min2(Real a, Real b) { return a < b ? a : b; }
KOKKOS_INLINE_FUNCTION constexpr Real max2(Real a, Real b) { return a > b ? a : b; }
KOKKOS_INLINE_FUNCTION constexpr Real clamp(Real a, Real lo, Real hi) { return a < lo ? lo : (a > hi ? hi : a); }
KOKKOS_INLINE_FUNCTION constexpr Real sign(Real a) { return a > 0 ? Real(1) : (a < 0 ? Real(-1) : Real(0)); }
KOKKOS_INLINE_FUNCTION Real safe_sqrt(Real a) { return kmath::sqrt(a > 0 ? a : Real(0)); }

}  // namespace gf
