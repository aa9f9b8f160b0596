#version 450
// Neighbour lists through the sorted grid: for each particle, the stable ids of up to
// pc.max_neighbours particles within the support (excluding itself) into list[i * pc.max_neighbours + k], the count into
// count[i]. Used by the grid oracle tests (count_neighbours gives the `neighbours` output field).
#define VKSPH_PUSH NeighbourListPush
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_NEIGHBOUR_LIST) writeonly buffer List { uint list[]; };
layout(std430, binding = B_NEIGHBOUR_COUNT) writeonly buffer Count { uint count[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  uint k = 0u;
  if (xi.w != 0.0) {
    NEIGHBOUR_LOOP_BEGIN(xi.xyz, position, cell_start, cell_end)
      if (j != i) {
        if (k < pc.max_neighbours) list[i * pc.max_neighbours + k] = id[j];
        ++k;
      }
    NEIGHBOUR_LOOP_END
  }
  count[i] = k;
}
