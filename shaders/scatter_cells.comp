#version 450
// Counting sort of the grid, step 3 (after the exclusive scan of the counts): each particle's
// (key, index) pair to its cell's offset plus its slot.
#define VKSPH_PUSH CountingSortPush
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_CELL_KEY) readonly buffer Keys { uint cell_key[]; };
layout(std430, binding = B_CELL_COUNT) readonly buffer Offsets { uint cell_offset[]; };
layout(std430, binding = B_CELL_RANK) readonly buffer Ranks { uint cell_rank[]; };
layout(std430, binding = B_PAIRS) writeonly buffer Pairs { uvec2 pairs[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint key = cell_key[i];
  uint bin = counting_bin(key, pc.outside_bin);
  pairs[cell_offset[bin] + cell_rank[i]] = uvec2(key, i);
}
