#version 450
// Surfaces, step 6: the grid edge of every vertex (4 * point + axis), in vertex order, so the
// vertex pass runs one invocation per vertex instead of one per point (sparse work diverges).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_CELL_INFO) readonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) readonly buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) readonly buffer Totals { uint brick_totals[]; };
layout(std430, binding = B_SURFACE_VERTEX_SOURCE) writeonly buffer Source { uint vertex_source[]; };

void main() {
  uint g = global_index();
  if (g >= pc.n) return;
  uint mask = cell_info[g] & 7u;
  if (mask == 0u) return;
  uint out_index = brick_totals[g / SURFACE_BRICK_POINTS] + vert_offset[g];
  for (uint a = 0u; a < 3u; ++a)
    if ((mask & (1u << a)) != 0u) vertex_source[out_index++] = 4u * g + a;
}
