#include "physics/flow/flow_remixing.hpp"

#include "kernels/segregation.hpp"
#include "physics/flow/allspeed_faces.hpp"

namespace gf {

using namespace flow;
using allspeed::face_box;
using allspeed::Faces;

namespace {

// A cell's remixing diffusivity, L sqrt(T) under the temperature law or L gamma_dot under the
// shear-rate law (L: setup's remixing_length or remixing_area): 0 in vacuum and in small cut cells, so
// that their faces carry nothing. A face takes the smaller of its two cells' (both laws are monotone
// in T or gamma_dot: the D of the face's smaller T or gamma_dot).
KOKKOS_INLINE_FUNCTION Real cell_diffusivity(const Array4& U, const Array4& gamma, const Faces& pf, Real vac, Real L,
                                             bool shear, int k, int j, int i) {
  const Real Phi = U(kPhi, k, j, i);
  if (!(Phi > vac) || pf.volume(k, j, i) < Real(0.5)) return 0;
  return shear ? shear_rate_remixing_diffusivity(L, gamma(0, k, j, i))
               : remixing_diffusivity(L, max2(U(kPT, k, j, i) / Phi, Real(0)));
}

}  // namespace

FlowRemixing::FlowRemixing(const FlowSetup& setup, const EBGeometry& eb) : setup_(setup), eb_(eb) {
  const Grid& g = setup.grid;
  Fx_ = Array3("remixing_flux_x", g.nk(), g.nj(), g.ni());
  Fy_ = Array3("remixing_flux_y", g.nk(), g.nj(), g.ni());
}

int FlowRemixing::substeps(const Array4& U, const Real dt, const Array4& gamma) const {
  const Grid g = setup_.grid;
  const Faces pf = allspeed::plane_faces(setup_, eb_);
  const Real vac = setup_.Phi_vacuum, L = scale();
  const bool shear = shear_law();
  Real rate = 0;
  par_reduce("remixing_rate", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    const Real Dc = cell_diffusivity(U, gamma, pf, vac, L, shear, k, j, i);
    if (!(Dc > 0)) return;
    // The largest face D of the cell is at most the cell's own (a face takes the smaller of two).
    const Real D = Dc / pf.volume(k, j, i);
    r = max2(r, (g.nx > 1 ? 2 * D / (g.dx * g.dx) : Real(0)) + (g.ny > 1 ? 2 * D / (g.dy * g.dy) : Real(0)));
  }, Kokkos::Max<Real>(rate));
  if (!(rate > 0)) return 0;
  return int(kmath::ceil(dt * rate / setup_.cfl));
}

void FlowRemixing::substep(const Array4& U, const Real dt_sub, const Array4& gamma) const {
  const Grid g = setup_.grid;
  const Faces pf = allspeed::plane_faces(setup_, eb_);
  const Real vac = setup_.Phi_vacuum, L = scale();
  const bool shear = shear_law();
  const Array3 Fx = Fx_, Fy = Fy_;
  // The flux through the low face of (k, j, i) in direction d, from the cells' own shares.
  const auto face = KOKKOS_LAMBDA(const int d, const int k, const int j, const int i) {
    const int jl = d == 1 ? j - 1 : j, il = d == 0 ? i - 1 : i;
    const Real ap = pf.aperture(d, k, j, i);
    const Real D_f = min2(cell_diffusivity(U, gamma, pf, vac, L, shear, k, jl, il),
                          cell_diffusivity(U, gamma, pf, vac, L, shear, k, j, i));
    if (!(ap > 0) || !(D_f > 0)) return Real(0);
    const Real PhiL = U(kPhi, k, jl, il), PhiR = U(kPhi, k, j, i);
    const Real cL = small_fraction(U(kSmall, k, jl, il), PhiL, vac), cR = small_fraction(U(kSmall, k, j, i), PhiR, vac);
    return ap * remixing_face_flux(cL, cR, min2(PhiL, PhiR), D_f, d == 0 ? g.dx : g.dy);
  };
  par_for("remixing_flux_x", face_box(g, 0), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Fx(k, j, i) = face(0, k, j, i);
  });
  par_for("remixing_flux_y", face_box(g, 1), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    Fy(k, j, i) = face(1, k, j, i);
  });
  const Real cx = dt_sub / g.dx, cy = dt_sub / g.dy;
  par_for("remixing_update", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const Real kap = pf.volume(k, j, i);
    if (!(kap > 0)) return;  // covered
    U(kSmall, k, j, i) -= (cx * (Fx(k, j, i + 1) - Fx(k, j, i)) + cy * (Fy(k, j + 1, i) - Fy(k, j, i))) / kap;
  });
}

}  // namespace gf
