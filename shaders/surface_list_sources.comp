#version 450
// Surfaces, step 6: the grid edge of every vertex (4 * point + axis) in vertex order and the cell
// of every triangle (16 * point + its index in the cell's case) in triangle order, so the emit
// passes run one invocation per vertex and per triangle instead of one per point (sparse work
// diverges). One invocation per row of 8 points; rows of bricks without any return at once.
#define VKSPH_PUSH SurfaceSourcesPush
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_CELL_INFO) readonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) readonly buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_TRI_OFFSET) readonly buffer TriOffset { uint tri_offset[]; };
layout(std430, binding = B_SURFACE_TABLE) readonly buffer Table { uint case_table[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) readonly buffer Totals { uint brick_totals[]; };
layout(std430, binding = B_SURFACE_VERTEX_SOURCE) writeonly buffer Source { uint vertex_source[]; };
layout(std430, binding = B_SURFACE_TRIANGLE_SOURCE) writeonly buffer TriSource { uint triangle_source[]; };

void main() {
  uint row = global_index();
  if (row >= pc.n) return;
  uint b = row / SURFACE_BRICK_ROWS;
  uint nb = S.brick_count;
  // scanned brick totals: vertices, then triangles; pc.vertex_total and pc.triangle_end end them
  uint vert_first = brick_totals[b], vert_end = b + 1u < nb ? brick_totals[b + 1u] : pc.vertex_total;
  uint tri_start = brick_totals[nb + b], tri_end = b + 1u < nb ? brick_totals[nb + b + 1u] : pc.triangle_end;
  if (vert_first == vert_end && tri_start == tri_end) return;  // a brick inside or outside
  uint tri_first = tri_start - brick_totals[nb];
  for (uint g = row * SURFACE_BRICK; g < (row + 1u) * SURFACE_BRICK; ++g) {
    uint info = cell_info[g];
    uint mask = info & 7u;
    uint out_index = vert_first + vert_offset[g];
    for (uint a = 0u; a < 3u; ++a)
      if ((mask & (1u << a)) != 0u) vertex_source[out_index++] = 4u * g + a;
    uint count = case_table[(info >> 8) * SURFACE_TABLE_STRIDE + SURFACE_TABLE_STRIDE - 1u];
    uint t_index = tri_first + tri_offset[g];
    for (uint t = 0u; t < count; ++t) triangle_source[t_index + t] = 16u * g + t;
  }
}
