#version 450
// Surfaces, step 3: the normalised SPH density f(p) = sum_j V W(|p - x_j|, r) at every point of
// the band's bricks (the colour field of Zhu & Bridson 2005 with volume V = spacing^3; f ~ 1 inside
// the fluid). One invocation per row of 8 points along x: the particles of the row's box grown by
// the support are visited once, and each adds to all 8 points of the row without branches (the
// spline is zero beyond the support; CPU devices run divergent branches both ways).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

SURFACE_NEIGHBOUR_BUFFERS
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_FIELD) writeonly buffer Field { float field[]; };

void main() {
  uint row = global_index();
  if (row >= pc.n) return;
  uint b = row / (SURFACE_BRICK_POINTS / SURFACE_BRICK);
  uint first = row * SURFACE_BRICK;
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + brick_local(first % SURFACE_BRICK_POINTS);
  vec3 p0 = S.origin.xyz + vec3(ip) * S.cell_size;
  vec3 p_last = p0 + vec3(float(SURFACE_BRICK - 1u) * S.cell_size, 0.0, 0.0);
  float f[SURFACE_BRICK];
  for (uint k = 0u; k < SURFACE_BRICK; ++k) f[k] = 0.0;
  float r2 = S.support * S.support;
  float q_scale = 2.0 / S.support;
  SURFACE_BOX_LOOP_BEGIN(p0 - vec3(S.support), p_last + vec3(S.support))
    vec3 xj = position_sorted[j].xyz;
    float ry = p0.y - xj.y, rz = p0.z - xj.z;
    float ryz2 = ry * ry + rz * rz;
    if (ryz2 >= r2) continue;
    float rx = p0.x - xj.x;
    for (uint k = 0u; k < SURFACE_BRICK; ++k) {
      float q = sqrt(rx * rx + ryz2) * q_scale;
      float t2 = max(2.0 - q, 0.0), t1 = max(1.0 - q, 0.0);
      f[k] += 0.25 * t2 * t2 * t2 - t1 * t1 * t1;
      rx += S.cell_size;
    }
  SURFACE_BOX_LOOP_END
  for (uint k = 0u; k < SURFACE_BRICK; ++k) field[first + k] = S.volume * S.kernel_norm * f[k];
}
