#version 450
// Surfaces, anisotropic step 3 (Yu & Turk 2013, eq. 16): f(p) = sum_j V det(G_j) P(|G_j (p - c_j)|)
// at every point of the band, c_j the smoothed centres; one invocation per row of 8 points along
// x, visiting the hashed cells within the gather radius of the row once; a particle adds only to
// the row's points within its reach.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"
#include "shaders/glsl/surface_anisotropic.glsl"

layout(std430, binding = B_POSITION_SORTED) readonly buffer PosS { vec4 position_sorted[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_CENTRES) readonly buffer Centres { vec4 centres[]; };
layout(std430, binding = B_SURFACE_ANISOTROPY) readonly buffer Aniso { vec4 anisotropy[]; };
layout(std430, binding = B_SURFACE_FIELD) writeonly buffer Field { float field[]; };

void main() {
  uint row = global_index();
  if (row >= pc.n) return;
  uint b = row / (SURFACE_BRICK_POINTS / SURFACE_BRICK);
  uint first = row * SURFACE_BRICK;
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + brick_local(first % SURFACE_BRICK_POINTS);
  vec3 p0 = S.origin.xyz + vec3(ip) * S.cell_size;
  float f[SURFACE_BRICK];
  for (uint k = 0u; k < SURFACE_BRICK; ++k) f[k] = 0.0;
  // the row's box grown by the gather radius
  float R = S.reach;
  ivec3 lo = hash_cell_of(p0 - vec3(R));
  ivec3 hi = hash_cell_of(p0 + vec3(float(SURFACE_BRICK - 1u) * S.cell_size, 0.0, 0.0) + vec3(R));
  for (int cz = lo.z; cz <= hi.z; ++cz)
    for (int cy = lo.y; cy <= hi.y; ++cy)
      for (int cx = lo.x; cx <= hi.x; ++cx) {
        ivec3 cell = ivec3(cx, cy, cz);
        uint key = hash_key(cell);
        uint s = cell_start[key];
        if (s == CELL_EMPTY) continue;
        uint e = cell_end[key];
        for (uint j = s; j < e; ++j) {
          vec4 c = centres[j];
          float ry = p0.y - c.y, rz = p0.z - c.z;
          float ryz2 = ry * ry + rz * rz;
          if (ryz2 >= c.w * c.w) continue;
          if (hash_cell_of(position_sorted[j].xyz) != cell) continue;
          vec4 g0 = anisotropy[2u * j], g1 = anisotropy[2u * j + 1u];
          float reach = sqrt(c.w * c.w - ryz2);
          int k_lo = max(0, int(ceil((c.x - reach - p0.x) / S.cell_size)) - 1);
          int k_hi = min(int(SURFACE_BRICK) - 1, int(floor((c.x + reach - p0.x) / S.cell_size)) + 1);
          for (int k = k_lo; k <= k_hi; ++k) {
            vec3 d = vec3(S.origin.x + float(ip.x + k) * S.cell_size - c.x, ry, rz);
            vec3 u = apply_g(g0, g1, d);
            float q2 = dot(u, u);
            if (q2 < 4.0) f[k] += g0.w * unit_spline(sqrt(q2));
          }
        }
      }
  for (uint k = 0u; k < SURFACE_BRICK; ++k) field[first + k] = S.volume * f[k];
}
