// Test support: a grid sort on the GPU against the CPU's std::sort.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/gpu/context.h"
#include "engine/grid.h"

namespace vksph::test {

// Uploads particle i's cell key keys[i] (to the cell keys and the pairs, padded with
// (KEY_OUTSIDE, index)), runs the grid's sort and checks the sorted pairs: (key, index) in
// std::sort's order (ties by index), a permutation of the indices, and the padding past n still
// (KEY_OUTSIDE, its own index). A fatal failure at the first wrong pair (call it inside
// ASSERT_NO_FATAL_FAILURE).
void check_grid_sort_matches_std_sort(gpu::Context& ctx, NeighbourGrid& grid, const std::vector<uint32_t>& keys);

}  // namespace vksph::test
