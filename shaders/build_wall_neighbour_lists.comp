#version 450
// DFSPH's walls with a constraint of their own, with the step's neighbour lists (issue #20 item 2):
// for each wall particle within the support of the domain (entry k of B_WALL_LIST), the sorted index
// of every fluid particle within the support, in the grid's order, into its P.neighbour_capacity
// slots, and the count (above the capacity: its loops walk the grid). dfsph_wall_factor and
// dfsph_wall_error read them until the positions move.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_WALL_LIST) readonly buffer WallList { uint wall_list[]; };
layout(std430, binding = B_DFSPH_WALL_NEIGHBOURS) writeonly buffer WallNeighbours { uint wall_neighbours[]; };
layout(std430, binding = B_DFSPH_WALL_NEIGHBOUR_COUNT) writeonly buffer WallNeighbourCount { uvec2 wall_neighbour_count[]; };

void main() {
  uint k = global_index();
  if (k >= pc.n) return;
  real3 xb = boundary_position[wall_list[k]].xyz;
  uint first = k * P.neighbour_capacity, fluid = 0u;
  NEIGHBOUR_LOOP_BEGIN(xb, position, cell_start, cell_end)
    if (fluid < P.neighbour_capacity) wall_neighbours[first + fluid] = j;
    ++fluid;
  NEIGHBOUR_LOOP_END
  wall_neighbour_count[k] = uvec2(fluid, 0u);
}
