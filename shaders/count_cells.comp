#version 450
// Counting sort of the grid, step 1: particles per cell (integer atomics); each particle keeps
// the slot it got. Bin pc.outside_bin (= cell count) holds the particles outside the grid.
#define VKSPH_PUSH CountingSortPush
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_CELL_KEY) readonly buffer Keys { uint cell_key[]; };
layout(std430, binding = B_CELL_COUNT) buffer Counts { uint cell_count[]; };
layout(std430, binding = B_CELL_RANK) writeonly buffer Ranks { uint cell_rank[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint key = cell_key[i];
  uint bin = counting_bin(key, pc.outside_bin);
  cell_rank[i] = atomicAdd(cell_count[bin], 1u);
}
