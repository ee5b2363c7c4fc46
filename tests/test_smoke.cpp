#include <gtest/gtest.h>

#include "kernels/types.hpp"

// The loop wrapper visits every cell of a box exactly once.
TEST(LoopWrapper, SumOverBoxCountsCells) {
  const gf::Box b{0, 1, 2, 7, 3, 11};
  const double n = gf::sum_over("test_count", b, KOKKOS_LAMBDA(int, int, int) { return 1.0; });
  EXPECT_EQ(n, double(b.size()));
}
