#include "physics/flow/flow_remixing.hpp"

#include "kernels/segregation.hpp"
#include "physics/flow/allspeed_faces.hpp"

namespace gf {

using namespace flow;
using allspeed::face_box;
using allspeed::Faces;

namespace {

// The T of a cell for the remixing diffusivity: 0 in vacuum and in small cut cells, so that their
// faces carry nothing.
KOKKOS_INLINE_FUNCTION Real mixing_T(const Array4& U, const Faces& pf, Real vac, int k, int j, int i) {
  const Real Phi = U(kPhi, k, j, i);
  if (!(Phi > vac) || pf.volume(k, j, i) < Real(0.5)) return 0;
  return max2(U(kPT, k, j, i) / Phi, Real(0));
}

}  // namespace

FlowRemixing::FlowRemixing(const FlowSetup& setup, const EBGeometry& eb) : setup_(setup), eb_(eb) {
  const Grid& g = setup.grid;
  Fx_ = Array3("remixing_flux_x", g.nk(), g.nj(), g.ni());
  Fy_ = Array3("remixing_flux_y", g.nk(), g.nj(), g.ni());
}

int FlowRemixing::substeps(const Array4& U, const Real dt) const {
  const Grid g = setup_.grid;
  const Faces pf = allspeed::plane_faces(setup_, eb_);
  const Real vac = setup_.Phi_vacuum, L_D = setup_.remixing_length;
  Real rate = 0;
  par_reduce("remixing_rate", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i, Real& r) {
    const Real T = mixing_T(U, pf, vac, k, j, i);
    if (!(T > 0)) return;
    // The largest face D of the cell is at most L_D sqrt(T) of the cell itself (face T = the min).
    const Real D = remixing_diffusivity(L_D, T) / pf.volume(k, j, i);
    r = max2(r, (g.nx > 1 ? 2 * D / (g.dx * g.dx) : Real(0)) + (g.ny > 1 ? 2 * D / (g.dy * g.dy) : Real(0)));
  }, Kokkos::Max<Real>(rate));
  if (!(rate > 0)) return 0;
  return int(kmath::ceil(dt * rate / setup_.cfl));
}

void FlowRemixing::substep(const Array4& U, const Real dt_sub) const {
  const Grid g = setup_.grid;
  const Faces pf = allspeed::plane_faces(setup_, eb_);
  const Real vac = setup_.Phi_vacuum, L_D = setup_.remixing_length;
  const Array3 Fx = Fx_, Fy = Fy_;
  // The flux through the low face of (k, j, i) in direction d, from the cells' own shares.
  const auto face = KOKKOS_LAMBDA(const int d, const int k, const int j, const int i) {
    const int jl = d == 1 ? j - 1 : j, il = d == 0 ? i - 1 : i;
    const Real ap = pf.aperture(d, k, j, i);
    const Real T_f = min2(mixing_T(U, pf, vac, k, jl, il), mixing_T(U, pf, vac, k, j, i));
    if (!(ap > 0) || !(T_f > 0)) return Real(0);
    const Real PhiL = U(kPhi, k, jl, il), PhiR = U(kPhi, k, j, i);
    const Real cL = small_fraction(U(kSmall, k, jl, il), PhiL, vac), cR = small_fraction(U(kSmall, k, j, i), PhiR, vac);
    return ap * remixing_face_flux(cL, cR, min2(PhiL, PhiR), remixing_diffusivity(L_D, T_f), d == 0 ? g.dx : g.dy);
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
