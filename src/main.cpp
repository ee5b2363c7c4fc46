// granflow command line: run, verify, info. Errors are caught here and mapped to exit codes.
#include <Kokkos_Core.hpp>

#include <cstdio>
#include <iostream>

#include "core/errors.hpp"
#include "core/runtime_info.hpp"

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  try {
    gf::print_runtime_info(std::cout);
    return gf::kExitOk;
  } catch (const gf::InputError& e) {
    std::cerr << "granflow: error: " << e.what() << "\n";
    return gf::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "granflow: error: " << e.what() << "\n";
    return gf::kExitOther;
  }
}
