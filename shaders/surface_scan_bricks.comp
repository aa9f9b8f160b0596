#version 450
// Surfaces, step 5: per brick, exclusive prefix sums of its 512 vertex and triangle counts in
// place, and the brick's totals for the device-wide scan (a serial loop per brick: cheaper than
// a barrier-based scan over every point on CPU devices, and as fast on GPUs at band sizes).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_SURFACE_VERT_OFFSET) buffer VertOffset { uint vert_offset[]; };
layout(std430, binding = B_SURFACE_TRI_OFFSET) buffer TriOffset { uint tri_offset[]; };
layout(std430, binding = B_SURFACE_BRICK_TOTALS) writeonly buffer Totals { uint brick_totals[]; };

void main() {
  uint b = global_index();
  if (b >= pc.n) return;
  uint base = b * SURFACE_BRICK_POINTS;
  uint nv = 0u, nt = 0u;
  for (uint l = 0u; l < SURFACE_BRICK_POINTS; ++l) {
    uint v = vert_offset[base + l], t = tri_offset[base + l];
    vert_offset[base + l] = nv;
    tri_offset[base + l] = nt;
    nv += v;
    nt += t;
  }
  brick_totals[b] = nv;
  brick_totals[pc.n + b] = nt;
}
