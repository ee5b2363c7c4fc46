// The face loop of physics/flux_divergence.hpp against fluxes whose divergence is known exactly:
// a linear flux field in 3D (the z direction no scene runs yet), a sided (well-balanced) flux whose
// corrections must reach the right cell, apertures that close faces, and a 2D flux refused on a 3D grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "physics/flux_divergence.hpp"

namespace {

using gf::Real;

gf::Grid grid3d() {
  gf::Grid g;
  g.nx = 5;
  g.ny = 4;
  g.nz = 3;
  g.dx = 0.5;
  g.dy = 0.25;
  g.dz = 2.0;
  g.x0 = -1.0;
  g.y0 = 3.0;
  g.z0 = 0.5;
  return g;
}

// F_d = a_d * (position of the face along d) + b_d for two components (the second scaled by -2):
// div F = a_0 + a_1 + a_2 exactly, whatever the grid.
struct LinearFlux {
  gf::Grid g;
  Real a[3], b[3];
  KOKKOS_INLINE_FUNCTION gf::FluxVec<2> operator()(int d, int k, int j, int i) const {
    const Real pos = d == 0 ? g.x0 + (i - g.ng) * g.dx : d == 1 ? g.y0 + (j - g.ng) * g.dy : g.z0 + (k - g.ngz()) * g.dz;
    gf::FluxVec<2> f;
    f.v[0] = a[d] * pos + b[d];
    f.v[1] = -2 * f.v[0];
    return f;
  }
};

// A constant flux with side corrections 1 (left cell) and 2 (right cell) of component d in direction d:
// each cell gets (f + 2) through its low face and gives (f + 1) through its high one, so
// dUdt(d) = 1 / h_d and the uncorrected component gets 0.
struct SidedConstantFlux {
  static constexpr int kDim = 2;
  KOKKOS_INLINE_FUNCTION gf::SidedFlux<2> operator()(int, int, int, int) const {
    gf::SidedFlux<2> out;
    out.f.v[0] = 0.75;
    out.f.v[1] = -0.5;
    out.corr_left = 1;
    out.corr_right = 2;
    return out;
  }
  KOKKOS_INLINE_FUNCTION static int corrected_component(int d) { return d; }
};

// Largest |dUdt(v) - expected[v]| over the interior cells.
Real worst_error(const gf::Grid& g, const gf::Array4& dUdt, const Real expected[2]) {
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dUdt);
  const gf::Box b = g.interior();
  Real worst = 0;
  for (int v = 0; v < 2; ++v)
    for (int k = b.kl; k < b.ku; ++k)
      for (int j = b.jl; j < b.ju; ++j)
        for (int i = b.il; i < b.iu; ++i) worst = std::max(worst, std::abs(h(v, k, j, i) - expected[v]));
  return worst;
}

}  // namespace

TEST(FluxDivergence, LinearFluxIn3DHasItsExactDivergence) {
  const gf::Grid g = grid3d();
  const LinearFlux flux{g, {0.3, -1.7, 2.5}, {4.0, -3.0, 7.0}};
  const gf::FaceFluxArrays F = gf::make_face_flux_arrays<2, false>("test_faces", g);
  gf::Array4 dUdt("test_dUdt", 2, g.nk(), g.nj(), g.ni());
  gf::flux_divergence<2>("test_linear_divergence", g, flux, F, dUdt);
  const Real div = 0.3 - 1.7 + 2.5;
  const Real expected[2] = {-div, 2 * div};
  EXPECT_LT(worst_error(g, dUdt, expected), 1e-12);
}

TEST(FluxDivergence, SidedCorrectionsReachTheCellOnTheirSide) {
  gf::Grid g = grid3d();
  g.nz = 1;
  const gf::FaceFluxArrays F = gf::make_face_flux_arrays<2, true>("test_sided_faces", g);
  gf::Array4 dUdt("test_sided_dUdt", 2, g.nk(), g.nj(), g.ni());
  gf::flux_divergence<2>("test_sided_divergence", g, SidedConstantFlux{}, F, dUdt);
  const Real expected[2] = {1 / g.dx, 1 / g.dy};
  EXPECT_LT(worst_error(g, dUdt, expected), 1e-12);
}

TEST(FluxDivergence, ClosedFacesAreNotComputed) {
  gf::Grid g = grid3d();
  g.nz = 1;
  const gf::FaceFluxArrays F = gf::make_face_flux_arrays<2, false>("test_masked_faces", g);
  Kokkos::deep_copy(F.dir[0], -99.0);
  Kokkos::deep_copy(F.dir[1], -99.0);
  // x faces open only at i = ng + 1, y faces all closed.
  gf::Array3 ax("test_ax", g.nk(), g.nj(), g.ni()), ay("test_ay", g.nk(), g.nj(), g.ni());
  auto ax_host = Kokkos::create_mirror_view(ax);
  Kokkos::deep_copy(ax_host, 0.0);
  for (int j = 0; j < g.nj(); ++j) ax_host(0, j, g.ng + 1) = 1;
  Kokkos::deep_copy(ax, ax_host);
  const gf::Array3 open[2] = {ax, ay};
  const LinearFlux flux{g, {1.0, 1.0, 0.0}, {0.0, 0.0, 0.0}};
  gf::compute_face_fluxes<2>("test_masked", g, flux, F, open);
  const auto fx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), F.dir[0]);
  const auto fy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), F.dir[1]);
  const gf::Box b = g.interior();
  for (int j = b.jl; j < b.ju; ++j) {
    for (int i = b.il; i <= b.iu; ++i) {
      const Real want = i == g.ng + 1 ? g.x0 + g.dx : -99.0;
      EXPECT_EQ(fx(0, 0, j, i), want) << "x face j " << j << " i " << i;
    }
  }
  for (int j = b.jl; j <= b.ju; ++j)
    for (int i = b.il; i < b.iu; ++i) EXPECT_EQ(fy(0, 0, j, i), -99.0);
}

TEST(FluxDivergence, ATwoDimensionalFluxOnAThreeDimensionalGridIsRefused) {
  const gf::Grid g = grid3d();
  const gf::FaceFluxArrays F = gf::make_face_flux_arrays<2, true>("test_refused_faces", g);
  gf::Array4 dUdt("test_refused_dUdt", 2, g.nk(), g.nj(), g.ni());
  EXPECT_THROW(gf::flux_divergence<2>("test_refused", g, SidedConstantFlux{}, F, dUdt), std::logic_error);
}
