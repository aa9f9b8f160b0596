#version 450
// Surfaces, step 3: the normalised SPH density f(p) = sum_j V W(|p - x_j|, r) at every point of
// the band's bricks (the colour field of Zhu & Bridson 2005 with volume V = spacing^3; f ~ 1 inside
// the fluid). One invocation per tile of TX x TY x TZ points: the particles of the tile's box grown
// by the support are visited once, and each adds to all TX points of a row along x whose axis
// passes within the support, without branches (the spline is zero beyond the support; CPU devices
// run divergent branches both ways).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

SURFACE_NEIGHBOUR_BUFFERS
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_FIELD) writeonly buffer Field { float field[]; };

// tile edges in points (TX TY TZ = SURFACE_BRICK_POINTS / SURFACE_FIELD_TILES)
#define TX 4u
#define TY 4u
#define TZ 2u

void main() {
  uint tile = global_index();
  if (tile >= pc.n) return;
  uint b = tile / SURFACE_FIELD_TILES;
  uint t = tile % SURFACE_FIELD_TILES;
  const uint NX = SURFACE_BRICK / TX, NY = SURFACE_BRICK / TY;
  ivec3 l0 = ivec3(TX * (t % NX), TY * ((t / NX) % NY), TZ * (t / (NX * NY)));
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + l0;
  vec3 p0 = S.origin.xyz + vec3(ip) * S.cell_size;
  vec3 p_last = p0 + vec3(TX - 1u, TY - 1u, TZ - 1u) * S.cell_size;
  float f[TX * TY * TZ];
  for (uint k = 0u; k < TX * TY * TZ; ++k) f[k] = 0.0;
  const float r2 = S.support * S.support, q_scale = 2.0 / S.support, cell = S.cell_size;
  SURFACE_BOX_LOOP_BEGIN(p0 - vec3(S.support), p_last + vec3(S.support))
    vec3 d0 = p0 - position_sorted[j].xyz;
    for (uint row = 0u; row < TY * TZ; ++row) {
      float ry = d0.y + float(row % TY) * cell, rz = d0.z + float(row / TY) * cell;
      float ryz2 = ry * ry + rz * rz;
      if (ryz2 >= r2) continue;
      float rx = d0.x;
      for (uint k = 0u; k < TX; ++k) {
        float q = sqrt(rx * rx + ryz2) * q_scale;
        float t2 = max(2.0 - q, 0.0), t1 = max(1.0 - q, 0.0);
        f[row * TX + k] += 0.25 * t2 * t2 * t2 - t1 * t1 * t1;
        rx += cell;
      }
    }
  SURFACE_BOX_LOOP_END
  uint base = b * SURFACE_BRICK_POINTS + local_index(l0);
  for (uint row = 0u; row < TY * TZ; ++row) {
    uint first = base + (row % TY) * SURFACE_BRICK + (row / TY) * SURFACE_BRICK * SURFACE_BRICK;
    for (uint k = 0u; k < TX; ++k) field[first + k] = S.volume * S.kernel_norm * f[row * TX + k];
  }
}
