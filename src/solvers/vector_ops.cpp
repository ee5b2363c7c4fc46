#include "solvers/vector_ops.hpp"

#include "core/errors.hpp"

namespace gf {

namespace {

// The component index is the slowest loop, like the layout: a 4D range over (c, k, j, i).
using ComponentPolicy = Kokkos::MDRangePolicy<ExecSpace, Kokkos::Rank<4>, Kokkos::IndexType<int>>;

ComponentPolicy over_components(const Box& b, const Array4& v) {
  return ComponentPolicy({0, b.kl, b.jl, b.il}, {v.extent_int(0), b.ku, b.ju, b.iu});
}

}  // namespace

Real dot(const Box& box, const Array4& x, const Array4& y) {
  Real s = 0;
  Kokkos::parallel_reduce(
      "gf::vector_dot", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i, Real& acc) {
        acc += x(c, k, j, i) * y(c, k, j, i);
      },
      Kokkos::Sum<Real>(s));
  return s;
}

void set_zero(const Box& box, const Array4& x) {
  Kokkos::parallel_for(
      "gf::vector_set_zero", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) { x(c, k, j, i) = 0; });
}

void copy(const Box& box, const Array4& src, const Array4& dst) {
  Kokkos::parallel_for(
      "gf::vector_copy", over_components(box, src),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) { dst(c, k, j, i) = src(c, k, j, i); });
}

void subtract(const Box& box, const Array4& b, const Array4& ax, const Array4& r) {
  Kokkos::parallel_for(
      "gf::vector_subtract", over_components(box, b),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) {
        r(c, k, j, i) = b(c, k, j, i) - ax(c, k, j, i);
      });
}

void axpy(const Box& box, const Real a, const Array4& x, const Array4& y) {
  Kokkos::parallel_for(
      "gf::vector_axpy", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) { y(c, k, j, i) += a * x(c, k, j, i); });
}

void add_scaled(const Box& box, const Array4& x, const Real a, const Array4& y, const Array4& out) {
  Kokkos::parallel_for(
      "gf::vector_add_scaled", over_components(box, x),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) {
        out(c, k, j, i) = x(c, k, j, i) + a * y(c, k, j, i);
      });
}

void add_scaled_into(const Box& box, const Array4& z, const Real beta, const Array4& p) {
  Kokkos::parallel_for(
      "gf::vector_add_scaled_into", over_components(box, z),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i) {
        p(c, k, j, i) = z(c, k, j, i) + beta * p(c, k, j, i);
      });
}

Real cg_step(const Box& box, const Real alpha, const Array4& p, const Array4& q, const Array4& x, const Array4& r) {
  Real rr = 0;
  Kokkos::parallel_reduce(
      "gf::vector_cg_step", over_components(box, p),
      KOKKOS_LAMBDA(const int c, const int k, const int j, const int i, Real& acc) {
        x(c, k, j, i) += alpha * p(c, k, j, i);
        const Real rn = r(c, k, j, i) - alpha * q(c, k, j, i);
        r(c, k, j, i) = rn;
        acc += rn * rn;
      },
      Kokkos::Sum<Real>(rr));
  return rr;
}

Array3 component(const Array4& v, const int c) { return Kokkos::subview(v, c, Kokkos::ALL, Kokkos::ALL, Kokkos::ALL); }

Array4 as_components(const Array3& v) {
  if (!v.span_is_contiguous()) throw InputError("as_components: the field is not contiguous");
  return Array4(v.data(), 1, v.extent(0), v.extent(1), v.extent(2));
}

void set_zero(const Box& box, const Array3& x) {
  par_for("gf::field_set_zero", box, KOKKOS_LAMBDA(const int k, const int j, const int i) { x(k, j, i) = 0; });
}

}  // namespace gf
