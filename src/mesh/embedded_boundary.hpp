#pragma once
// Cut-cell geometry of the drum wall on a Grid, computed once on device from the exact circle.
// Every cell (ghosts included) gets the straight-cut moments of kernels/cutcell.hpp; a 3D grid
// repeats the 2D section in every k plane (the drum is a cylinder along z).
#include "kernels/cutcell.hpp"
#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf {

struct EBGeometry {
  Array3 kappa;     // fluid volume fraction (nk, nj, ni)
  Array3 wall_len;  // wall segment length [m]
  Array3 wnx, wny;  // unit wall normal, out of the fluid
  Array3 wcx, wcy;  // wall centroid
  Array3 vcx, vcy;  // fluid-area centroid
  Array3 ax;        // (nk, nj, ni+1): aperture of face i-1/2, between cells i-1 and i
  Array3 ay;        // (nk, nj+1, ni): aperture of face j-1/2
};

EBGeometry build_circle_geometry(const Grid& grid, CircleWall wall);

}  // namespace gf
