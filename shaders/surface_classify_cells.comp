#version 450
// Surfaces, step 4 (Lorensen & Cline 1987): the cube case of the cell whose lowest corner is each
// point and which of the point's own +x/+y/+z edges the surface crosses (one welded vertex per
// crossed edge); points outside the band read f = 0. One invocation per brick, row by row along x
// (the inside bits of the 9 x 2 x 2 points a row's cells touch are read once), keeping the
// exclusive prefix sums of the vertex and triangle counts inside the brick as it goes (a serial
// loop per brick: cheaper than a barrier-based scan on CPU devices) and the brick's totals for
// the device-wide scan.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_BRICK_NEIGHBOURS) readonly buffer Nbrs { uint brick_neighbours[]; };
layout(std430, binding = B_SURFACE_FIELD) readonly buffer Field { float field[]; };
layout(std430, binding = B_SURFACE_TABLE) readonly buffer Table { uint case_table[]; };
layout(std430, binding = B_SURFACE_CELL_INFO) writeonly buffer Info { uint cell_info[]; };
layout(std430, binding = B_SURFACE_VERT_OFFSET) writeonly buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_TRI_OFFSET) writeonly buffer TriOffset { uint tri_offset[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) writeonly buffer Totals { uint brick_totals[]; };

void main() {
  uint b = global_index();
  if (b >= pc.n) return;
  uint nv = 0u, nt = 0u;
  for (uint row = 0u; row < SURFACE_BRICK_ROWS; ++row) {
    uint y = row % SURFACE_BRICK, z = row / SURFACE_BRICK;
    // bit x (0..8) of bits[dy + 2 dz]: the point (x, y + dy, z + dz) is inside
    uint bits[4];
    for (uint s = 0u; s < 4u; ++s) {
      uint qy = y + (s & 1u), qz = z + (s >> 1);
      uint nb = 13u + 3u * uint(qy >= SURFACE_BRICK) + 9u * uint(qz >= SURFACE_BRICK);
      uint local = SURFACE_BRICK * ((qy & 7u) + SURFACE_BRICK * (qz & 7u));
      uint m = 0u;
      uint bb = brick_neighbours[b * 27u + nb];
      if (bb != SURFACE_NO_BRICK) {
        uint base = bb * SURFACE_BRICK_POINTS + local;
        for (uint k = 0u; k < SURFACE_BRICK; ++k) m |= uint(field[base + k] > S.iso) << k;
      }
      uint bx = brick_neighbours[b * 27u + nb + 1u];
      if (bx != SURFACE_NO_BRICK) m |= uint(field[bx * SURFACE_BRICK_POINTS + local] > S.iso) << SURFACE_BRICK;
      bits[s] = m;
    }
    uint first = b * SURFACE_BRICK_POINTS + row * SURFACE_BRICK;
    for (uint k = 0u; k < SURFACE_BRICK; ++k) {
      uint cube = 0u;
      for (uint c = 0u; c < 8u; ++c) cube |= ((bits[(c >> 1) & 3u] >> (k + (c & 1u))) & 1u) << c;
      // edges +x, +y, +z from corner 0 end at corners 1, 2, 4
      uint inside0 = cube & 1u;
      uint mask = 0u;
      if (((cube >> 1) & 1u) != inside0) mask |= 1u;
      if (((cube >> 2) & 1u) != inside0) mask |= 2u;
      if (((cube >> 4) & 1u) != inside0) mask |= 4u;
      cell_info[first + k] = mask | (cube << 8);
      vert_offset[first + k] = nv;
      tri_offset[first + k] = nt;
      nv += bitCount(mask);
      nt += case_table[cube * SURFACE_TABLE_STRIDE + SURFACE_TABLE_STRIDE - 1u];
    }
  }
  brick_totals[b] = nv;
  brick_totals[pc.n + b] = nt;
}
