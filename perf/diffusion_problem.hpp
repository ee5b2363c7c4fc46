#pragma once
// Implicit-diffusion problems for the solver benchmarks, built on device (harmonic face
// conductances, square cells, Dirichlet walls as conductance eta / (h/2) in a and a_wall):
//   SquarePoisson: -div(grad u) = f on the unit square, walls on its sides (the case of
//                  tests/test_multigrid.cpp VcycleFactorIsGridIndependent), no jumps;
//   DrumUniform:   the drum (cells outside radius 0.47 covered: identity rows, no-slip staircase
//                  wall next to them), conductance 1e-2 and mass 1 everywhere;
//   DrumContrast:  the same drum with a static core of conductance 1e6 (contrast 1e8) and a
//                  near-vacuum band above y = 0.7 with mass 1e-6 of the bed's.
#include "solvers/cell_operator.hpp"

namespace gf::bench {

enum class DiffusionCase : int { SquarePoisson = 0, DrumUniform = 1, DrumContrast = 2 };
const char* case_name(DiffusionCase c);

struct DiffusionProblem {
  CellOperator op;
  Array3 b;
};

DiffusionProblem make_diffusion_problem(int n, DiffusionCase kind);

}  // namespace gf::bench
