#pragma once
// The one face loop. A face-flux functor gives the flux of all NV components through the low face
// of cell (k, j, i) in direction d (face i-1/2 for d = 0):
//   FluxVec<NV> operator()(int d, int k, int j, int i) const
// A well-balanced scheme adds a correction to one component that differs for the cells on the two
// sides of the face; its functor returns SidedFlux<NV> instead and names the component with a static
// corrected_component(d). flux_divergence turns either into
//   dUdt(v, k, j, i) = -sum_d (F_d(i+1/2) - F_d(i-1/2)) / h_d
// Loop pattern: each face's flux is computed once into a face array (one kernel per direction),
// then a cell loop differences them. perf/ measures it against the fused per-cell loop that
// evaluates each face from both of its cells: faster for every flux here (docs/performance.md).
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf {

template <int NV>
struct FluxVec {
  Real v[NV];
};

// The flux through a face and the side-dependent correction of one of its components, as the
// cell on the left (corr_left) and on the right (corr_right) of the face add it.
template <int NV>
struct SidedFlux {
  FluxVec<NV> f;
  Real corr_left, corr_right;
};

// A variable, not a function: device code may read it without CUDA's relaxed-constexpr flag.
template <int NV, class FaceFlux>
inline constexpr bool is_sided_flux =
    std::is_same_v<decltype(std::declval<const FaceFlux&>()(0, 0, 0, 0)), SidedFlux<NV>>;

// Directions a functor handles: its static kDim if it has one (the flow flux is 2D), else 3.
template <class FaceFlux, class = void>
struct face_flux_dim : std::integral_constant<int, 3> {};
template <class FaceFlux>
struct face_flux_dim<FaceFlux, std::void_t<decltype(FaceFlux::kDim)>> : std::integral_constant<int, FaceFlux::kDim> {};

// Face storage: per direction d < grid.dim(), the flux through the low face of each cell in
// components 0..NV-1, for sided fluxes the left and right corrections in NV and NV + 1.
struct FaceFluxArrays {
  Array4 dir[3];
};

template <int NV, bool kSided>
FaceFluxArrays make_face_flux_arrays(const std::string& label, const Grid& g) {
  FaceFluxArrays F;
  const char* names[3] = {"_x", "_y", "_z"};
  for (int d = 0; d < g.dim(); ++d) F.dir[d] = Array4(label + names[d], kSided ? NV + 2 : NV, g.nk(), g.nj(), g.ni());
  return F;
}

namespace detail {
// Stores one face's flux (and, for a sided flux, its two corrections) into the face array. Overloads,
// not `if constexpr` in the kernel: nvcc cannot capture a variable first used inside `if constexpr`.
template <int NV>
KOKKOS_INLINE_FUNCTION void store_face_flux(const Array4& Fd, int k, int j, int i, const FluxVec<NV>& f) {
  for (int v = 0; v < NV; ++v) Fd(v, k, j, i) = f.v[v];
}
template <int NV>
KOKKOS_INLINE_FUNCTION void store_face_flux(const Array4& Fd, int k, int j, int i, const SidedFlux<NV>& f) {
  for (int v = 0; v < NV; ++v) Fd(v, k, j, i) = f.f.v[v];
  Fd(NV, k, j, i) = f.corr_left;
  Fd(NV + 1, k, j, i) = f.corr_right;
}

// One direction's faces. D is a template parameter so that the functor's stencil offsets are
// compile-time constants once inlined: with a run-time d the advection flux ran 1.5x slower.
template <int D, int NV, class FaceFlux>
void compute_faces_along(const std::string& label, const Grid& grid, const FaceFlux& face_flux, const Array4& Fd,
                         const Array3& ap, bool masked) {
  Box faces = grid.interior();
  (D == 0 ? faces.iu : D == 1 ? faces.ju : faces.ku) += 1;
  par_for(label.c_str(), faces, KOKKOS_LAMBDA(const int k, const int j, const int i) {
    if (masked && !(ap(k, j, i) > 0)) return;
    store_face_flux<NV>(Fd, k, j, i, face_flux(D, k, j, i));
  });
}
}  // namespace detail

// Fills F with the flux of every interior face (the low faces of the interior cells and the high
// faces of the last ones). open, if given, holds one aperture array per direction: faces with
// aperture 0 are skipped and keep whatever F held.
template <int NV, class FaceFlux>
void compute_face_fluxes(const std::string& label, const Grid& grid, const FaceFlux& face_flux,
                         const FaceFluxArrays& F, const Array3* open = nullptr) {
  if (grid.dim() > face_flux_dim<FaceFlux>::value) throw std::logic_error(label + ": a 2D face flux on a 3D grid");
  const bool masked = open != nullptr;
  detail::compute_faces_along<0, NV>(label + "_x", grid, face_flux, F.dir[0], masked ? open[0] : Array3(), masked);
  detail::compute_faces_along<1, NV>(label + "_y", grid, face_flux, F.dir[1], masked ? open[1] : Array3(), masked);
  if constexpr (face_flux_dim<FaceFlux>::value == 3) {
    if (grid.dim() == 3) {
      detail::compute_faces_along<2, NV>(label + "_z", grid, face_flux, F.dir[2], masked ? open[2] : Array3(), masked);
    }
  }
}

// The flux through the low face of (k, j, i) in direction d of component v as the cell on the right
// of that face (for_right) or on its left adds it.
template <int NV, class FaceFlux>
KOKKOS_INLINE_FUNCTION Real stored_face_flux(const Array4& Fd, int d, int v, int k, int j, int i, bool for_right) {
  if constexpr (is_sided_flux<NV, FaceFlux>) {
    if (v == FaceFlux::corrected_component(d)) return Fd(v, k, j, i) + Fd(for_right ? NV + 1 : NV, k, j, i);
  }
  return Fd(v, k, j, i);
}

namespace detail {
template <int NV, class FaceFlux, bool kThreeD>
void difference_faces(const std::string& label, const Grid& grid, const FaceFluxArrays& F, const Array4& dUdt) {
  // Whole arrays in the capture, used outside the `if constexpr` first: nvcc cannot capture a
  // variable first used inside one (docs/portability.md).
  const Real ih[3] = {1 / grid.dx, 1 / grid.dy, 1 / grid.dz};
  const FaceFluxArrays faces = F;
  par_for(label.c_str(), grid.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    for (int v = 0; v < NV; ++v) {
      Real acc = (stored_face_flux<NV, FaceFlux>(faces.dir[0], 0, v, k, j, i, true) -
                  stored_face_flux<NV, FaceFlux>(faces.dir[0], 0, v, k, j, i + 1, false)) * ih[0];
      acc += (stored_face_flux<NV, FaceFlux>(faces.dir[1], 1, v, k, j, i, true) -
              stored_face_flux<NV, FaceFlux>(faces.dir[1], 1, v, k, j + 1, i, false)) * ih[1];
      if constexpr (kThreeD) {
        acc += (stored_face_flux<NV, FaceFlux>(faces.dir[2], 2, v, k, j, i, true) -
                stored_face_flux<NV, FaceFlux>(faces.dir[2], 2, v, k + 1, j, i, false)) * ih[2];
      }
      dUdt(v, k, j, i) = acc;
    }
  });
}
}  // namespace detail

template <int NV, class FaceFlux>
void flux_divergence(const std::string& label, const Grid& grid, const FaceFlux& face_flux, const FaceFluxArrays& F,
                     const Array4& dUdt) {
  compute_face_fluxes<NV>(label + "_face_flux", grid, face_flux, F);
  if constexpr (face_flux_dim<FaceFlux>::value == 3) {
    if (grid.dim() == 3) return detail::difference_faces<NV, FaceFlux, true>(label, grid, F, dUdt);
  }
  detail::difference_faces<NV, FaceFlux, false>(label, grid, F, dUdt);
}

// Offsets of the cell m steps along direction d from (k, j, i).
KOKKOS_INLINE_FUNCTION void step_along(int d, int m, int& k, int& j, int& i) {
  if (d == 0) i += m;
  else if (d == 1) j += m;
  else k += m;
}

}  // namespace gf
