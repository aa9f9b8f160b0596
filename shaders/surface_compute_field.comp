#version 450
// Surfaces, step 3: the normalised SPH density f(p) = sum_j V W(|p - x_j|, r) at every point of
// the band's bricks (the colour field of Zhu & Bridson 2005 with volume V = spacing^3; f ~ 1 inside
// the fluid). One invocation per row of 8 points along x: the row's hashed cells are visited once,
// and each particle adds to the points of the row within its support.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_POSITION_SORTED) readonly buffer PosS { vec4 position_sorted[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_FIELD) writeonly buffer Field { float field[]; };

void main() {
  uint row = global_index();
  if (row >= pc.n) return;
  uint b = row / (SURFACE_BRICK_POINTS / SURFACE_BRICK);
  uint first = row * SURFACE_BRICK;
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + brick_local(first % SURFACE_BRICK_POINTS);
  vec3 p0 = S.origin.xyz + vec3(ip) * S.cell_size;
  float x_last = S.origin.x + float(ip.x + int(SURFACE_BRICK) - 1) * S.cell_size;
  float f[SURFACE_BRICK];
  for (uint k = 0u; k < SURFACE_BRICK; ++k) f[k] = 0.0;
  float r2 = S.support * S.support;
  ivec3 c0 = hash_cell_of(p0);
  int cx_lo = int(floor((p0.x - S.support - S.origin.x) / S.support));
  int cx_hi = int(floor((x_last + S.support - S.origin.x) / S.support));
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int cx = cx_lo; cx <= cx_hi; ++cx) {
        ivec3 cell = ivec3(cx, c0.y + dy, c0.z + dz);
        uint key = hash_key(cell);
        uint s = cell_start[key];
        if (s == CELL_EMPTY) continue;
        uint e = cell_end[key];
        for (uint j = s; j < e; ++j) {
          vec3 xj = position_sorted[j].xyz;
          float ry = p0.y - xj.y, rz = p0.z - xj.z;
          float ryz2 = ry * ry + rz * rz;
          if (ryz2 >= r2) continue;
          if (hash_cell_of(xj) != cell) continue;
          // only the row's points within the support: |x_k - x_j| < sqrt(r^2 - ryz^2)
          float reach = sqrt(r2 - ryz2);
          int k_lo = max(0, int(ceil((xj.x - reach - p0.x) / S.cell_size)) - 1);
          int k_hi = min(int(SURFACE_BRICK) - 1, int(floor((xj.x + reach - p0.x) / S.cell_size)) + 1);
          for (int k = k_lo; k <= k_hi; ++k) {
            float rx = S.origin.x + float(ip.x + k) * S.cell_size - xj.x;
            float d2 = rx * rx + ryz2;
            if (d2 < r2) f[k] += spline_w(sqrt(d2));
          }
        }
      }
  for (uint k = 0u; k < SURFACE_BRICK; ++k) field[first + k] = S.volume * f[k];
}
