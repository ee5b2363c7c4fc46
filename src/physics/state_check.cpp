#include "physics/state_check.hpp"

#include <cstdio>

namespace gf {

namespace {

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Values of every component of one cell, copied to the host.
std::vector<double> cell_values(const State& st, const CellIndex& c) {
  const int nvar = st.layout.nvar();
  const int k = c.k + st.grid.ngz(), j = c.j + st.grid.ng, i = c.i + st.grid.ng;
  Array1 values("cell_values", nvar);
  const Array4 U = st.U;
  Kokkos::parallel_for("describe_cell_copy", Kokkos::RangePolicy<ExecSpace>(0, nvar),
                       KOKKOS_LAMBDA(const int v) { values(v) = U(v, k, j, i); });
  auto h = Kokkos::create_mirror_view_and_copy(HostSpace(), values);
  return std::vector<double>(h.data(), h.data() + nvar);
}

}  // namespace

std::string describe_cell(const State& st, const CellIndex& c) {
  const Grid& g = st.grid;
  std::string s = "cell i = " + std::to_string(c.i) + ", j = " + std::to_string(c.j) + ", k = " + std::to_string(c.k) +
                  " (x = " + format_number(g.xc(c.i + g.ng)) + ", y = " + format_number(g.yc(c.j + g.ng));
  if (g.nz > 1) s += ", z = " + format_number(g.zc(c.k + g.ngz()));
  s += "):";
  const std::vector<double> v = cell_values(st, c);
  const char* axis = "xyz";
  bool first = true;
  for (const FieldDesc& f : st.layout.fields()) {
    for (int n = 0; n < f.ncomp; ++n) {
      std::string name = f.name;
      if (f.vector) name += std::string("[") + axis[n] + "]";
      s += (first ? " " : ", ") + name + " = " + format_number(v[f.first + n]);
      first = false;
    }
  }
  return s;
}

std::optional<std::string> find_non_finite_and_save(const State& st, const Array4& save) {
  const Array4 U = st.U;
  const int nvar = st.layout.nvar();
  const Box b = st.grid.interior();
  const long long nx = st.grid.nx, ny = st.grid.ny;
  long long first = LLONG_MAX;
  par_reduce("state_check_non_finite_and_save", b, KOKKOS_LAMBDA(const int k, const int j, const int i, long long& m) {
    bool bad = false;
    for (int v = 0; v < nvar; ++v) {
      const Real u = U(v, k, j, i);
      save(v, k, j, i) = u;
      bad = bad || !kmath::isfinite(u);
    }
    const long long n = ((k - b.kl) * ny + (j - b.jl)) * nx + (i - b.il);
    if (bad && n < m) m = n;
  }, Kokkos::Min<long long>(first));
  if (first == LLONG_MAX) return std::nullopt;
  return find_non_finite(st);  // the rare path: name the cell and count the others
}

std::optional<std::string> find_non_finite(const State& st) {
  const Array4 U = st.U;
  const int nvar = st.layout.nvar();
  const auto non_finite = KOKKOS_LAMBDA(const int k, const int j, const int i) {
    for (int v = 0; v < nvar; ++v)
      if (!kmath::isfinite(U(v, k, j, i))) return true;
    return false;
  };
  const auto cell = first_cell_where("state_check_non_finite", st.grid, non_finite);
  if (!cell) return std::nullopt;
  const long long n = count_cells_where("state_count_non_finite", st.grid, non_finite);
  return "non-finite value in " + describe_cell(st, *cell) + " (" + std::to_string(n) + " of " +
         std::to_string(st.grid.cells()) + " cells non-finite)";
}

}  // namespace gf
