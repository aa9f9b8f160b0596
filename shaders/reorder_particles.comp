#version 450
// Gather the particle fields into sorted order (coherent neighbour reads); the id array travels
// with them so output maps back to stable ids.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PAIRS) readonly buffer Pairs { uvec2 pairs[]; };
layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_VELOCITY) readonly buffer Vel { real4 velocity[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_POSITION_SORTED) writeonly buffer PosS { real4 position_sorted[]; };
layout(std430, binding = B_VELOCITY_SORTED) writeonly buffer VelS { real4 velocity_sorted[]; };
layout(std430, binding = B_ID_SORTED) writeonly buffer IdsS { uint id_sorted[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint src = pairs[i].y;
  position_sorted[i] = position[src];
  velocity_sorted[i] = velocity[src];
  id_sorted[i] = id[src];
}
