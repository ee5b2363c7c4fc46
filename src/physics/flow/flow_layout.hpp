#pragma once
// Component indices of the flow state U and of the primitive work array W.
namespace gf::flow {

// Conserved: Phi, Phi u_x, Phi u_y, Phi T [, phi]
constexpr int kPhi = 0, kMx = 1, kMy = 2, kPT = 3, kSmall = 4;
template <bool kSeg>
constexpr int num_conserved() { return kSeg ? 5 : 4; }

// Primitive (with ghosts): Phi, u_x, u_y, T, c, p
constexpr int wPhi = 0, wUx = 1, wUy = 2, wT = 3, wC = 4, wP = 5, kNumPrim = 6;

}  // namespace gf::flow
