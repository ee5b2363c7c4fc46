#pragma once
// A steady segregation-remixing column, uniform in x, against its exact profile (Gray & Chugunov
// 2006): ln(1/c - 1) linear in height. Shared by the temperature-law and shear-rate-law columns.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mesh/grid.hpp"

namespace gf::test {

struct ColumnResult {
  double slope_error;  // |fitted slope / exact slope - 1|
  double mass_drift, small_drift;
  int cells_fitted;
  double c_bottom, c_top;
  bool monotone;  // c falls with height over the fitted rows
};

// Fits the least-squares slope of ln(1/c - 1) of the row means of c (g.nx x g.ny cells, row-major)
// against height over rows 0..top, and fills r's fit, shares and monotonicity from it.
inline double fit_log_odds_slope(const Grid& g, const std::vector<double>& c, int top, ColumnResult& r) {
  double sy = 0, sz = 0, syy = 0, syz = 0, c_below = 2;
  r.monotone = true;
  for (int j = 0; j <= top; ++j) {
    double cm = 0;
    for (int i = 0; i < g.nx; ++i) cm += c[j * g.nx + i] / g.nx;
    r.monotone = r.monotone && cm < c_below;
    c_below = cm;
    const double y = (j + 0.5) * g.dy, z = std::log(1 / cm - 1);
    sy += y;
    sz += z;
    syy += y * y;
    syz += y * z;
  }
  const int n = top + 1;
  r.cells_fitted = n;
  r.c_bottom = c[0];
  r.c_top = c[top * g.nx];
  return (n * syz - sy * sz) / (n * syy - sy * sy);
}

inline double relative_drift(double before, double after) { return std::abs(after - before) / before; }

// run(ny) for each grid: conservative to 1e-12, segregated (c_bottom above c_bottom_min, c_top below
// c_top_max) and monotone over at least half the rows, the slope error falling at better than
// min_order and below 1% on the finest grid.
template <int N, class Run>
void expect_column_converges(const char* label, const int (&ny)[N], double min_order, double c_bottom_min,
                             double c_top_max, const Run& run) {
  double e[N];
  for (int l = 0; l < N; ++l) {
    const ColumnResult r = run(ny[l]);
    e[l] = r.slope_error;
    EXPECT_LT(r.mass_drift, 1e-12);
    EXPECT_LT(r.small_drift, 1e-12);
    EXPECT_GT(r.c_bottom, c_bottom_min);  // it segregated, small particles at the bottom, and remixing
    EXPECT_LT(r.c_top, c_top_max);        // keeps a smooth profile between the pure phases
    EXPECT_TRUE(r.monotone);
    EXPECT_GE(r.cells_fitted, ny[l] / 2);
  }
  for (int l = 1; l < N; ++l) {
    const double order = std::log2(e[l - 1] / e[l]);
    std::printf("%s 4x%d: slope error %.3e, order %.2f\n", label, ny[l], e[l], order);
    EXPECT_GT(order, min_order);
  }
  EXPECT_LT(e[N - 1], 0.01);
}

}  // namespace gf::test
