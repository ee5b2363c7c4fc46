#pragma once
#include <ostream>

namespace gf {
// Version, Kokkos version, enabled backends, the execution space in use and its concurrency.
void print_runtime_info(std::ostream& os);
}  // namespace gf
