#pragma once
// The conserved state of a scene: one Array4 (component, k, j, i) plus the names of its fields.
// Output, checkpoints, ghost filling and tests iterate over this one registry.
#include <string>
#include <vector>

#include "kernels/types.hpp"
#include "mesh/grid.hpp"

namespace gf {

constexpr int kMaxVars = 8;

struct FieldDesc {
  std::string name;  // MODEL.md symbol of the conserved quantity, e.g. "Phi", "Phi_u", "Phi_T", "phi"
  int first;         // first component in the state array
  int ncomp;         // 1 for scalars, dim for vectors
  bool vector;       // true if components are x, y (, z) of a vector (their sign flips at mirrors)
};

class StateLayout {
 public:
  int add_scalar(const std::string& name) { return add(name, 1, false); }
  int add_vector(const std::string& name, int dim) { return add(name, dim, true); }
  int nvar() const { return nvar_; }
  const std::vector<FieldDesc>& fields() const { return fields_; }
  const FieldDesc& find(const std::string& name) const;

 private:
  int add(const std::string& name, int ncomp, bool vector);
  std::vector<FieldDesc> fields_;
  int nvar_ = 0;
};

struct State {
  Grid grid;
  StateLayout layout;
  Array4 U;  // conserved variables with ghosts
  Real time = 0;
  long long step = 0;
};

State make_state(const Grid& grid, const StateLayout& layout);

}  // namespace gf
