#version 450
// DFSPH walls with a density constraint of their own (issue #16 item 1). A wall particle b is a
// frozen fluid particle: rho_b = sum_b' psi_b' W_bb' + sum_f m W_bf (Akinci et al. 2012 psi_b =
// rho0 V_b) and, as it cannot move, the Jacobi diagonal of its constraint rho_b = rho0 is its fluid
// neighbours' response alone: alpha_b = rho_b / sum_f |m grad W_bf|^2 (Bender & Koschier 2017,
// eq. 11 without the particle's own motion), capped at alpha_0 as dfsph_compute_factor's. Without it the first fluid row beside a wall lattice
// that continues the fluid's has F + B = 0: its own kappa cannot hold it off the wall and the rows
// above push it in (docs/PHYSICS.md, DFSPH). One invocation per wall particle fluid can reach.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_DFSPH_WALL) buffer Wall { real4 wall[]; };
layout(std430, binding = B_WALL_LIST) readonly buffer WallList { uint wall_list[]; };
layout(std430, binding = B_DFSPH_WALL_NEIGHBOURS) readonly buffer WallNeighbours { uint wall_neighbours[]; };
layout(std430, binding = B_DFSPH_WALL_NEIGHBOUR_COUNT) readonly buffer WallNeighbourCount { uvec2 wall_neighbour_count[]; };

void main() {
  uint k = global_index();
  if (k >= pc.n) return;
  uint b = wall_list[k];
  real3 xb = boundary_position[b].xyz;
  // the walls' share: static walls keep it from the set-up (FLAG_WALL_SHARE), moving bodies change it
  precise real walls = wall[b].z;
  if ((pc.flags & FLAG_WALL_SHARE) != 0u) {
    walls = 0.0;
    NEIGHBOUR_LOOP_BEGIN(xb, boundary_position, boundary_cell_start, boundary_cell_end)
      walls += kernel_w(sqrt(r2));
    NEIGHBOUR_LOOP_END
    walls *= P.rest_density * P.boundary_volume;
  }
  precise real fluid = 0.0;
  precise real grad2 = 0.0;
  LISTED_NEIGHBOUR_LOOP_BEGIN(wall_neighbours, wall_neighbour_count, k, 0u, xb, position, cell_start, cell_end)
    if (position[j].w != 0.0) {
      real rlen = sqrt(r2);
      fluid += kernel_w(rlen);
      real3 g = P.mass * kernel_grad(r, rlen);
      grad2 += dot(g, g);
    }
  LISTED_NEIGHBOUR_LOOP_END
  real rho = walls + P.mass * fluid;
  wall[b] = real4(rho, grad2 > 0.0 ? min(rho / grad2, P.dfsph_alpha_max) : 0.0, walls, 0.0);
}
