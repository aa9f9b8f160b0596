#version 450
// The step's neighbour lists (issue #20 item 2): for each fluid particle, the sorted index j of every
// fluid and then every boundary particle within the support, in the grid's own order (cells dz, dy,
// dx; within a cell by sorted index, self included), into its P.neighbour_capacity slots, and the two
// counts. A particle with more neighbours than slots keeps its counts (their sum above the capacity
// sends its loops back to the grid) and writes only the slots it has. Inactive particles: 0, 0.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_STEP_NEIGHBOURS) writeonly buffer StepNeighbours { uint step_neighbours[]; };
layout(std430, binding = B_STEP_NEIGHBOUR_COUNT) writeonly buffer StepNeighbourCount { uvec2 step_neighbour_count[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  uint fluid = 0u, boundary = 0u;
  if (xi.w != 0.0) {
    uint first = i * P.neighbour_capacity;
    NEIGHBOUR_LOOP_BEGIN(xi.xyz, position, cell_start, cell_end)
      if (fluid < P.neighbour_capacity) step_neighbours[first + fluid] = j;
      ++fluid;
    NEIGHBOUR_LOOP_END
    if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
      NEIGHBOUR_LOOP_BEGIN(xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
        if (fluid + boundary < P.neighbour_capacity) step_neighbours[first + fluid + boundary] = j;
        ++boundary;
      NEIGHBOUR_LOOP_END
    }
  }
  step_neighbour_count[i] = uvec2(fluid, boundary);
}
