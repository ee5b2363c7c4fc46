#include "solvers/pcg.hpp"

namespace gf {

void PcgWorkspace::reserve(const int ncomp, const int nk, const int nj, const int ni) {
  const bool sized = r.extent_int(0) == ncomp && r.extent_int(1) == nk && r.extent_int(2) == nj &&
                     r.extent_int(3) == ni;
  if (sized) return;
  r = Array4("gf::pcg_r", ncomp, nk, nj, ni);
  z = Array4("gf::pcg_z", ncomp, nk, nj, ni);
  p = Array4("gf::pcg_p", ncomp, nk, nj, ni);
  q = Array4("gf::pcg_q", ncomp, nk, nj, ni);
}

}  // namespace gf
