#version 450
// Surfaces, step 4 (Lorensen & Cline 1987): the cube case of the cell whose lowest corner is each
// point, its triangle count from the case table, and which of the point's own +x/+y/+z edges the
// surface crosses (one welded vertex per crossed edge). Points outside the band read f = 0.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_BRICK_NEIGHBOURS) readonly buffer Nbrs { uint brick_neighbours[]; };
layout(std430, binding = B_SURFACE_FIELD) readonly buffer Field { float field[]; };
layout(std430, binding = B_SURFACE_TABLE) readonly buffer Table { uint case_table[]; };
layout(std430, binding = B_SURFACE_CELL_INFO) writeonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) writeonly buffer VertCount { uint vert_count[]; };
layout(std430, binding = B_SURFACE_TRI_OFFSET) writeonly buffer TriCount { uint tri_count[]; };

#include "shaders/glsl/surface_bricks.glsl"

void main() {
  uint g = global_index();
  if (g >= pc.n) return;
  uint b = g / SURFACE_BRICK_POINTS;
  ivec3 l = brick_local(g % SURFACE_BRICK_POINTS);
  uint cube = 0u;
  for (uint k = 0u; k < 8u; ++k) {
    uint q = point_at(b, l, corner_offset(k));
    float v = q == SURFACE_NO_BRICK ? 0.0 : field[q];
    if (v > S.iso) cube |= 1u << k;
  }
  // edges +x, +y, +z from corner 0 end at corners 1, 2, 4
  uint inside0 = cube & 1u;
  uint mask = 0u;
  if (((cube >> 1) & 1u) != inside0) mask |= 1u;
  if (((cube >> 2) & 1u) != inside0) mask |= 2u;
  if (((cube >> 4) & 1u) != inside0) mask |= 4u;
  cell_info[g] = mask | (cube << 8);
  vert_count[g] = bitCount(mask);
  tri_count[g] = case_table[cube * SURFACE_TABLE_STRIDE + SURFACE_TABLE_STRIDE - 1u];
}
