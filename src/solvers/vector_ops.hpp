#pragma once
// What a Krylov solver needs on multi-component fields (component, k, j, i), over every component
// and the cells of one box: dot products and the fused CG updates, each a single kernel.
#include "kernels/types.hpp"

namespace gf {

Real dot(const Box& box, const Array4& x, const Array4& y);
void set_zero(const Box& box, const Array4& x);
void copy(const Box& box, const Array4& src, const Array4& dst);
// r = b - ax
void subtract(const Box& box, const Array4& b, const Array4& ax, const Array4& r);
// p = z + beta p
void add_scaled_into(const Box& box, const Array4& z, Real beta, const Array4& p);
// y += a x
void axpy(const Box& box, Real a, const Array4& x, const Array4& y);
// out = x + a y
void add_scaled(const Box& box, const Array4& x, Real a, const Array4& y, const Array4& out);
// x += alpha p, r -= alpha q; returns r . r
Real cg_step(const Box& box, Real alpha, const Array4& p, const Array4& q, const Array4& x, const Array4& r);

// Component c of a multi-component field, as a scalar field sharing its memory.
Array3 component(const Array4& v, int c);
// A one-component view of a scalar field, sharing its memory (the field must be contiguous).
Array4 as_components(const Array3& v);
void set_zero(const Box& box, const Array3& x);

}  // namespace gf
