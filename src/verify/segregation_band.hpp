#pragma once
// Exact solution of a periodic band of small particles (host code), for the tilted-gravity scene.
// Along the up coordinate s (s = x . n, n = -g/|g|) the share obeys d_t c + d_s f(c) = 0 with
// f(c) = -q c (1 - c) (convex, f' = q (2c - 1)), periodic with period L. Initially c = 1 on
// [s1, s1 + w) (mod L), 0 elsewhere:
//   upper edge s1 + w: small below large, f(1) = f(0) = 0, a stationary shock (Lax: f'(1) = q > 0 > -q);
//   lower edge s1: large below small, a centred fan c = (1 + (s - s1) / (q t)) / 2 on |s - s1| <= q t.
// Valid until the fan reaches the shock above (t = w/q) or its periodic image below (t = (L - w)/q).
#include "kernels/math.hpp"

namespace gf::verify {

struct SegregationBand {
  Real L, w, q, s1;
  SegregationBand(Real L, Real w, Real q, Real s1);  // throws InputError unless L > 0, 0 < w < L, q > 0
  Real valid_until() const;                           // min(w, L - w) / q
  Real c(Real s, Real t) const;                       // throws InputError beyond valid_until()
};

}  // namespace gf::verify
