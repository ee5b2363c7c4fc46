// GoogleTest entry point: Kokkos is initialised once for the whole suite.
#include <Kokkos_Core.hpp>
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  // Keeps Kokkos from printing OMP_PROC_BIND advice into the test list that CTest discovers.
  setenv("OMP_PROC_BIND", "false", 0);
  ::testing::InitGoogleTest(&argc, argv);
  Kokkos::ScopeGuard kokkos(argc, argv);
  return RUN_ALL_TESTS();
}
