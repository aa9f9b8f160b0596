#version 450
// Surfaces, anisotropic step 3 (Yu & Turk 2013, eq. 16): f(p) = sum_j V det(G_j) P(|G_j (p - c_j)|)
// at every point of the band, c_j the smoothed centres; one invocation per row of 8 points along
// x, visiting the particles of the row's box grown by the gather radius once; each adds to all 8
// points without branches (P is zero beyond its support).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"
#include "shaders/glsl/surface_anisotropic.glsl"

SURFACE_NEIGHBOUR_BUFFERS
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
  // the particles of the row's box grown by the gather radius
  float R = S.reach;
  vec3 p_last = p0 + vec3(float(SURFACE_BRICK - 1u) * S.cell_size, 0.0, 0.0);
  SURFACE_BOX_LOOP_BEGIN(p0 - vec3(R), p_last + vec3(R))
    vec4 c = centres[j];
    float ry = p0.y - c.y, rz = p0.z - c.z;
    float ryz2 = ry * ry + rz * rz;
    if (ryz2 >= c.w * c.w) continue;
    vec4 g0 = anisotropy[2u * j], g1 = anisotropy[2u * j + 1u];
    vec3 d = vec3(p0.x - c.x, ry, rz);
    vec3 u = apply_g(g0, g1, d);
    vec3 du = vec3(g0.x, g1.x, g1.y) * S.cell_size;  // G (cell, 0, 0)
    for (uint k = 0u; k < SURFACE_BRICK; ++k) {
      f[k] += g0.w * unit_spline(length(u));
      u += du;
    }
  SURFACE_BOX_LOOP_END
  for (uint k = 0u; k < SURFACE_BRICK; ++k) field[first + k] = S.volume * f[k];
}
