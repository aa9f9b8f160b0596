#version 450
// Surfaces, step 6: the grid edge of every vertex (4 * point + axis), in vertex order, so the
// vertex pass runs one invocation per vertex instead of one per point (sparse work diverges).
// One invocation per row of 8 points.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_CELL_INFO) readonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) readonly buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) readonly buffer Totals { uint brick_totals[]; };
layout(std430, binding = B_SURFACE_VERTEX_SOURCE) writeonly buffer Source { uint vertex_source[]; };

void main() {
  uint row = global_index();
  if (row >= pc.n) return;
  uint brick_first = brick_totals[row / SURFACE_BRICK_ROWS];
  for (uint g = row * SURFACE_BRICK; g < (row + 1u) * SURFACE_BRICK; ++g) {
    uint mask = cell_info[g] & 7u;
    if (mask == 0u) continue;
    uint out_index = brick_first + vert_offset[g];
    for (uint a = 0u; a < 3u; ++a)
      if ((mask & (1u << a)) != 0u) vertex_source[out_index++] = 4u * g + a;
  }
}
