#include "mesh/fields.hpp"

#include <stdexcept>

namespace gf {

int StateLayout::add(const std::string& name, int ncomp, bool vector) {
  for (const auto& f : fields_)
    if (f.name == name) throw std::logic_error("StateLayout: field '" + name + "' added twice");
  if (nvar_ + ncomp > kMaxVars) throw std::logic_error("StateLayout: more than kMaxVars components");
  fields_.push_back({name, nvar_, ncomp, vector});
  nvar_ += ncomp;
  return fields_.back().first;
}

const FieldDesc& StateLayout::find(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return f;
  throw std::logic_error("StateLayout: no field '" + name + "'");
}

State make_state(const Grid& grid, const StateLayout& layout) {
  State s;
  s.grid = grid;
  s.layout = layout;
  s.U = Array4("U", layout.nvar(), grid.nk(), grid.nj(), grid.ni());
  return s;
}

}  // namespace gf
