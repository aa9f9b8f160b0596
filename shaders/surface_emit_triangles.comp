#version 450
// Surfaces, step 8: the triangles of every cell from the case table; each corner is the welded
// vertex of a cell edge, found at the edge's lower point: its vertex offset plus the number of
// that point's crossed edges on lower axes. One invocation per triangle (its cell from surface_list_sources).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_BRICK_NEIGHBOURS) readonly buffer Nbrs { uint brick_neighbours[]; };
layout(std430, binding = B_SURFACE_TABLE) readonly buffer Table { uint case_table[]; };
layout(std430, binding = B_SURFACE_CELL_INFO) readonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) readonly buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_TRIANGLE_SOURCE) readonly buffer TriSource { uint triangle_source[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) readonly buffer Totals { uint brick_totals[]; };
layout(std430, binding = B_SURFACE_TRIANGLES) writeonly buffer Tris { uint triangles[]; };

#include "shaders/glsl/surface_bricks.glsl"

void main() {
  uint ti = global_index();
  if (ti >= pc.n) return;
  uint src = triangle_source[ti];
  uint g = src >> 4;
  uint packed = case_table[(cell_info[g] >> 8) * SURFACE_TABLE_STRIDE + (src & 15u)];
  uint b = g / SURFACE_BRICK_POINTS;
  ivec3 l = brick_local(g % SURFACE_BRICK_POINTS);
  for (uint k = 0u; k < 3u; ++k) {
    uint e = (packed >> (4u * k)) & 15u;
    int a = int(e >> 2);
    ivec3 o = ivec3(0);
    o[(a + 1) % 3] = int(e & 1u);
    o[(a + 2) % 3] = int((e >> 1) & 1u);
    uint q = point_at(b, l, o);
    uint v = q == SURFACE_NO_BRICK ? 0u
             : brick_totals[q / SURFACE_BRICK_POINTS] + vert_offset[q] + bitCount(cell_info[q] & ((1u << a) - 1u));
    triangles[3u * ti + k] = v;
  }
}
