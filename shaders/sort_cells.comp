#version 450
// Counting sort of the grid, step 4: order each cell's pairs by particle index (insertion sort,
// one invocation per cell), so the result is the bitonic sort's, bit for bit.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_CELL_COUNT) readonly buffer Offsets { uint cell_offset[]; };
layout(std430, binding = B_PAIRS) buffer Pairs { uvec2 pairs[]; };

void main() {
  uint c = global_index();
  if (c > pc.a) return;
  uint begin = cell_offset[c];
  uint end = c < pc.a ? cell_offset[c + 1u] : pc.n;
  for (uint i = begin + 1u; i < end; ++i) {
    uvec2 x = pairs[i];
    uint j = i;
    while (j > begin && pairs[j - 1u].y > x.y) {
      pairs[j] = pairs[j - 1u];
      --j;
    }
    pairs[j] = x;
  }
}
