#include "tests/support/sort_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>

namespace vksph::test {

void check_grid_sort_matches_std_sort(gpu::Context& ctx, NeighbourGrid& grid, const std::vector<uint32_t>& keys) {
  const uint32_t n = uint32_t(keys.size());
  ASSERT_LE(n, grid.padded());
  if (n > 0) grid.cell_key().upload(keys.data(), keys.size() * 4);
  std::vector<uint32_t> flat(2ull * grid.padded(), gpu::KEY_OUTSIDE);
  for (uint32_t i = 0; i < grid.padded(); ++i) flat[2ull * i + 1] = i;
  for (uint32_t i = 0; i < n; ++i) flat[2ull * i] = keys[i];
  grid.pairs().upload(flat.data(), flat.size() * 4);
  gpu::Bindings set(ctx);
  grid.bind(set);
  gpu::Stream s(ctx);
  s.begin();
  grid.record_sort(s, set);
  s.submit_and_wait();
  auto out = grid.pairs().read<uint32_t>(2ull * grid.padded());
  std::vector<std::pair<uint32_t, uint32_t>> want(n);
  for (uint32_t i = 0; i < n; ++i) want[i] = {keys[i], i};
  std::sort(want.begin(), want.end());
  std::vector<bool> seen(n, false);
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(out[2ull * i], want[i].first) << "key at " << i;
    ASSERT_EQ(out[2ull * i + 1], want[i].second) << "index at " << i << " (ties broken by index)";
    ASSERT_FALSE(seen[out[2ull * i + 1]]);
    seen[out[2ull * i + 1]] = true;
  }
  // The padding: sorted last by the bitonic sort, untouched by the others, so the same bits.
  for (uint32_t i = n; i < grid.padded(); ++i) {
    ASSERT_EQ(out[2ull * i], gpu::KEY_OUTSIDE) << "padding at " << i;
    ASSERT_EQ(out[2ull * i + 1], i) << "padding at " << i;
  }
}

}  // namespace vksph::test
