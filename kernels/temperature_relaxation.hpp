#pragma once
// Exact update of the stiff local T source (MODEL.md section 4) with the velocity gradient and
// G, p_y, Phi frozen over the step:
//   Phi dT/dt = 3/2 eta S2 - eps Phi T = eps0 (G Phi T + p_y) (T_eq - T) / sqrt(T),
//   T_eq = 3 eta0 S2 / (2 eps0),  S2 = 2 D:D (symmetric stress) or |grad u|^2 (gradient form).
// With a = eps0 G, r^2 = p_y / (G Phi) (the T at which kinetic and yield pressure are equal, <= T0),
// e = T_eq and s = sqrt(T) this is separable:
//   ds/dt = a (s^2 + r^2) (e - s^2) / (2 s^2),
//   dt    = 2/(a (e + r^2)) [ e/(e - s^2) - r^2/(s^2 + r^2) ] ds.
// Integrated in u (s = s_e tanh u below T_eq, s = s_e coth u above it), t(u) is s_e u plus an atan
// term bounded by r pi/2: nearly linear, so a bracketed Newton converges in a few steps. T_eq = 0 is
// closed form (MODEL 5.1 Haff for r = 0, 5.2 tan solution with finite-time extinction for r > 0).
#include "kernels/closures.hpp"

namespace gf {

KOKKOS_INLINE_FUNCTION Real equilibrium_temperature(Real S2, Material m) {
  return Real(1.5) * m.eta0 * max2(S2, Real(0)) / m.eps0;
}

namespace relaxation_detail {

constexpr int kMaxIterations = 60;
constexpr Real kTolerance = 1e-15;
// tanh(u) rounds to 1 for u > 19.1: beyond this u, T equals T_eq to round-off.
constexpr Real kSaturatedU = 20;
// Below this argument x - atan(x) and atanh(x) - x are summed as series (the direct difference
// would lose 3 ulp / x^2 relative); above it the direct form is accurate to 2e-13.
constexpr Real kSeriesBelow = 0.125;

// x - atan(x) for x >= 0: x^3 (1/3 - x^2/5 + x^4/7 - ...).
KOKKOS_INLINE_FUNCTION Real x_minus_atan(Real x) {
  if (x >= kSeriesBelow) return x - kmath::atan(x);
  const Real x2 = x * x;
  Real sum = 0;
  for (int k = 10; k >= 1; --k) sum = (k % 2 == 1 ? Real(1) : Real(-1)) / Real(2 * k + 1) + x2 * sum;
  return x * x2 * sum;
}

// atanh(x) - x for 0 <= x < kSeriesBelow: x^3 (1/3 + x^2/5 + x^4/7 + ...).
KOKKOS_INLINE_FUNCTION Real atanh_minus_x_small(Real x) {
  const Real x2 = x * x;
  Real sum = 0;
  for (int k = 10; k >= 1; --k) sum = Real(1) / Real(2 * k + 1) + x2 * sum;
  return x * x2 * sum;
}

// u - tanh(u) for u >= 0, accurate to a few ulp relative at every u.
KOKKOS_INLINE_FUNCTION Real u_minus_tanh(Real u) {
  const Real sigma = kmath::tanh(u);
  return sigma < kSeriesBelow ? atanh_minus_x_small(sigma) : u - sigma;
}

struct ValueSlope {
  Real value, slope;
};

// Root of an increasing residual inside [lo, hi] (sign change assumed): Newton, falling back to
// bisection whenever the Newton point leaves the bracket. A Newton point beyond an end first tries
// that end once: the root can sit on it to round-off (e.g. lo or hi exact up to a saturated atan).
// Stops at a relative step of kTolerance, or once steps below kNoiseFloor stop halving: the
// residual's round-off then dominates and further steps only wander within it.
// Fixed iteration cap for device code.
constexpr Real kNoiseFloor = 1e-12;
template <class Residual>
KOKKOS_INLINE_FUNCTION Real solve_increasing(const Residual& f, Real lo, Real hi, Real u) {
  Real previous_step = hi - lo;
  bool lo_tried = false, hi_tried = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    const ValueSlope v = f(u);
    if (v.value == 0) return u;
    if (v.value < 0) lo = u;
    else hi = u;
    Real next = u - v.value / v.slope;
    if (next > hi && !hi_tried) {
      next = hi;
      hi_tried = true;
    } else if (next < lo && !lo_tried) {
      next = lo;
      lo_tried = true;
    } else if (!(next >= lo && next <= hi)) {
      next = Real(0.5) * (lo + hi);  // also catches inf/NaN
    }
    const Real step = kmath::fabs(next - u), scale = kmath::fabs(next);
    const bool converged = step <= kTolerance * scale || hi - lo <= kTolerance * hi;
    const bool at_noise_floor = step <= kNoiseFloor * scale && step > Real(0.5) * previous_step;
    if (converged || at_noise_floor) return next;
    previous_step = step;
    u = next;
  }
  return u;
}

// Below T_eq, s = s_e tanh(u): Psi(u) = s_e (u - tanh u) + r (y - atan y), y = s/r, and
// t(u) - t(u0) = 2 (Psi(u) - Psi(u0)) / (a (e + r^2)). Psi is convex in u.
struct HeatingResidual {
  Real s_e, r, target;
  KOKKOS_INLINE_FUNCTION Real psi(Real u) const {
    return s_e * u_minus_tanh(u) + r * x_minus_atan(s_e * kmath::tanh(u) / r);
  }
  KOKKOS_INLINE_FUNCTION ValueSlope operator()(Real u) const {
    const Real sigma = kmath::tanh(u);
    const Real y = s_e * sigma / r;
    const Real y2_over_1py2 = y > 1 ? 1 / (1 + 1 / (y * y)) : y * y / (1 + y * y);
    return {psi(u) - target, s_e * (sigma * sigma + (1 - sigma * sigma) * y2_over_1py2)};
  }
};

// Above T_eq, s = s_e coth(u): t(u) - t(u0) = 2 (s_e (u - u0) + r (atan(r/s) - atan(r/s0))) / (a (e + r^2)).
// The atan difference is taken in its small-argument form (atan(s0/r) - atan(s/r)) when s0 < r.
// The residual is concave in u.
struct CoolingResidual {
  Real s_e, r, e, u0, K, atan0;
  bool below_r;  // s0 < r
  KOKKOS_INLINE_FUNCTION ValueSlope operator()(Real u) const {
    const Real sigma = kmath::tanh(u);
    const Real d_atan = below_r ? atan0 - kmath::atan(s_e / (sigma * r)) : kmath::atan(r * sigma / s_e) - atan0;
    const Real r2 = r * r;
    return {s_e * (u - u0) + r * d_atan - K, s_e * (1 + r2 * (1 - sigma * sigma) / (e + r2 * sigma * sigma))};
  }
};

// s0 < s_e: T rises toward e, never above it. K = a (e + r^2) dt / 2.
KOKKOS_INLINE_FUNCTION Real heat_toward(Real T_in, Real e, Real r, Real K) {
  const Real s_e = kmath::sqrt(e), s0 = kmath::sqrt(T_in);
  const Real u0 = kmath::atanh(s0 / s_e);
  if (!(u0 < kSaturatedU)) return e;
  Real u = u0 + K / s_e;  // r = 0: t is linear in u
  if (r > 0) {
    HeatingResidual residual{s_e, r, 0};
    residual.target = residual.psi(u0) + K;
    // The atan term lies in [0, r (atan(s_e/r) - atan(s0/r))], which brackets s_e (u - u0).
    const Real lo = u0 + K / s_e;
    if (!(lo < kSaturatedU)) return e;
    Real hi = u0 + (K + r * (kmath::atan(s_e / r) - kmath::atan(s0 / r))) / s_e;
    if (hi > kSaturatedU) {
      hi = kSaturatedU;
      if (residual(hi).value <= 0) return e;
    }
    // Start from the small-u (cubic) behaviour Psi ~ s_e (1 + e/r^2) u^3 / 3; harmless elsewhere.
    const Real u_cubic = kmath::cbrt(u0 * u0 * u0 + 3 * K / (s_e * (1 + e / (r * r))));
    u = solve_increasing(residual, lo, hi, clamp(u_cubic, lo, hi));
  }
  const Real sigma = kmath::tanh(u);
  return clamp(e * sigma * sigma, T_in, e);
}

// T_eq = 0: s = r tan(atan(s0/r) - a r dt/2) (zero from the extinction time on), or Haff for r = 0.
KOKKOS_INLINE_FUNCTION Real cool_to_rest(Real T_in, Real r, Real half_a_dt) {
  const Real s0 = kmath::sqrt(T_in);
  Real s;
  if (r > 0) {
    const Real theta = kmath::atan(s0 / r) - half_a_dt * r;
    s = theta > 0 ? r * kmath::tan(theta) : Real(0);
  } else {
    s = s0 / (1 + half_a_dt * s0);
  }
  return min2(s * s, T_in);
}

// s0 > s_e > 0: T falls toward e, never below it.
KOKKOS_INLINE_FUNCTION Real cool_toward(Real T_in, Real e, Real r, Real half_a_dt) {
  const Real s_e = kmath::sqrt(e), s0 = kmath::sqrt(T_in);
  const Real K = half_a_dt * (e + r * r);
  const Real u0 = kmath::atanh(s_e / s0);
  if (!(u0 < kSaturatedU)) return e;
  Real u = u0 + K / s_e;  // r = 0
  if (r > 0) {
    const bool below_r = s0 < r;
    const CoolingResidual residual{s_e, r, e, u0, K, below_r ? kmath::atan(s0 / r) : kmath::atan(r / s0), below_r};
    // The atan term lies in [0, r (atan(r/s_e) - atan(r/s0))].
    const Real lo = u0 + max2(K - r * (kmath::atan(r / s_e) - kmath::atan(r / s0)), Real(0)) / s_e;
    if (!(lo < kSaturatedU)) return e;
    Real hi = u0 + K / s_e;
    if (hi > kSaturatedU) {
      hi = kSaturatedU;
      if (residual(hi).value <= 0) return e;
    }
    // Start from the cooling without heating (an upper bound on s, so a point right of the root in
    // u); on a concave residual Newton then lands left of the root once and climbs monotonically.
    const Real theta = kmath::atan(s0 / r) - half_a_dt * r;
    const Real s_no_heating = theta > 0 ? r * kmath::tan(theta) : Real(0);
    const Real u_start = s_no_heating > s_e ? kmath::atanh(s_e / s_no_heating) : lo;
    u = solve_increasing(residual, lo, hi, clamp(u_start, lo, hi));
  }
  const Real sigma = kmath::tanh(u);
  return clamp(e / (sigma * sigma), e, T_in);
}

}  // namespace relaxation_detail

// T after dt under heating 3/2 eta S2 and dissipation eps Phi T with S2, G, p_y, Phi frozen: the exact
// solution of the frozen-coefficient ODE. Always within [min(T, T_eq), max(T, T_eq)], monotone in dt,
// exactly 0 from the extinction time on when T_eq = 0 and p_y > 0. From T = 0 with T_eq > 0 it takes
// the solution that leaves 0 (the only one when p_y > 0, the limit p_y -> 0 otherwise).
// Requires eps0 > 0 and G >= 1; p_y > 0 with Phi <= 0 cannot come from p_yield and is treated as p_y = 0.
KOKKOS_INLINE_FUNCTION Real relax_temperature(Real T, Real dt, Real S2, Real G, Real p_y, Real Phi, Material m) {
  const Real T_in = max2(T, Real(0));
  const Real e = equilibrium_temperature(S2, m);
  if (!(dt > 0) || T_in == e) return T_in;
  const Real r = (p_y > 0 && Phi > 0) ? kmath::sqrt(p_y / (G * Phi)) : Real(0);
  const Real half_a_dt = Real(0.5) * m.eps0 * G * dt;
  if (T_in < e) return relaxation_detail::heat_toward(T_in, e, r, half_a_dt * (e + r * r));
  if (e == 0) return relaxation_detail::cool_to_rest(T_in, r, half_a_dt);
  return relaxation_detail::cool_toward(T_in, e, r, half_a_dt);
}

}  // namespace gf
