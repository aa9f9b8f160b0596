#version 450
// Surfaces, step 2 (after the counting sort): particle positions (and velocities when they are
// interpolated) gathered into hashed-cell order for coherent neighbour reads.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_PAIRS) readonly buffer Pairs { uvec2 pairs[]; };
layout(std430, binding = B_POSITION) readonly buffer Pos { vec4 position[]; };
layout(std430, binding = B_VELOCITY) readonly buffer Vel { vec4 velocity[]; };
layout(std430, binding = B_POSITION_SORTED) writeonly buffer PosS { vec4 position_sorted[]; };
layout(std430, binding = B_VELOCITY_SORTED) writeonly buffer VelS { vec4 velocity_sorted[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint src = pairs[i].y;
  position_sorted[i] = position[src];
  if ((S.flags & SURFACE_VELOCITY) != 0u) velocity_sorted[i] = velocity[src];
}
