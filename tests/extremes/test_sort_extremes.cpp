// The radix grid sort at sizes past the default suite (ctest -L extremes): more workgroups than one
// dispatch dimension holds (a 2D dispatch whose spare groups must do nothing) and millions of pairs
// in one cell, against the CPU (std::sort order: key, then index).
#include <algorithm>
#include <random>

#include "engine/gpu/primitives.h"
#include "engine/grid.h"
#include "tests/support/gpu_test.h"
#include "tests/support/sort_check.h"

using namespace vksph;
using vksph::test::GpuTest;

// 65 535 x 256 + 1 pairs need a second row of workgroups at 256 wide: half of them in one cell, the
// rest random over 2^20 cells or outside the grid.
TEST_F(GpuTest, RadixGridSortPastOneDispatchDimension) {
  const uint32_t n = 65535u * 256u + 1u, cells = 1u << 20;
  std::mt19937 rng(5);
  std::vector<uint32_t> key(n);
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t r = rng();
    key[i] = r % 2 ? 777 : r % 11 == 0 ? gpu::KEY_OUTSIDE : (r >> 8) % cells;
  }
  NeighbourGrid grid(ctx(), n, cells, GridSort::radix, "x_");
  ASSERT_NO_FATAL_FAILURE(vksph::test::check_grid_sort_matches_std_sort(ctx(), grid, key));
}
