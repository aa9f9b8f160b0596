#version 450
// Counting sort of the grid, step 4: the final slot of each particle inside its cell is the number
// of the cell's particles with a smaller index (ties broken by index, so the result is the bitonic
// sort's, bit for bit), counted over the cell's range of the first scatter; scatter_cells then runs
// again with these slots. One loop of the cell's size per particle, whatever order the atomics of
// count_cells gave (an insertion sort per cell degraded to n^2 / 2 steps when they came shuffled).
#define VKSPH_PUSH CountingSortPush
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_CELL_KEY) readonly buffer Keys { uint cell_key[]; };
layout(std430, binding = B_CELL_COUNT) readonly buffer Offsets { uint cell_offset[]; };
layout(std430, binding = B_PAIRS) readonly buffer Pairs { uvec2 pairs[]; };
layout(std430, binding = B_CELL_RANK) writeonly buffer Ranks { uint cell_rank[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint key = cell_key[i];
  uint bin = counting_bin(key, pc.outside_bin);
  uint begin = cell_offset[bin];
  uint end = bin < pc.outside_bin ? cell_offset[bin + 1u] : pc.n;
  uint rank = 0u;
  for (uint s = begin; s < end; ++s) rank += pairs[s].y < i ? 1u : 0u;
  cell_rank[i] = rank;
}
