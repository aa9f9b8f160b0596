#version 450
// DFSPH, both solvers: the wall particles' kappa_b from their own constraint (dfsph_wall_factor):
// constant density, kappa_b = max(rho_b + dt Drho_b/Dt - rho0, 0) alpha_b / dt^2; divergence-free,
// kappa_b = max(Drho_b/Dt, 0) alpha_b / dt, with Drho_b/Dt = sum_f m (v_b - v_f) . grad W_bf
// (Bender & Koschier 2017, eqs. 12-16; v_b = 0 but on a moving body). Walls push, never pull. Runs beside
// dfsph_density_error / dfsph_divergence_error on the same velocities; dfsph_correct_velocity applies
// it to the fluid as a neighbour's kappa_j.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_VELOCITY) readonly buffer Vel { real4 velocity[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_DFSPH_WALL) readonly buffer Wall { real4 wall[]; };
layout(std430, binding = B_DFSPH_WALL_KAPPA) writeonly buffer WallKappa { real wall_kappa[]; };
layout(std430, binding = B_WALL_LIST) readonly buffer WallList { uint wall_list[]; };
layout(std430, binding = B_SOLVER_STATE) readonly buffer State { LoopState state; };
layout(std430, binding = B_BOUNDARY_VELOCITY) readonly buffer BVel { real4 boundary_velocity[]; };  // BODIES_MOVE
layout(std430, binding = B_DFSPH_WALL_NEIGHBOURS) readonly buffer WallNeighbours { uint wall_neighbours[]; };
layout(std430, binding = B_DFSPH_WALL_NEIGHBOUR_COUNT) readonly buffer WallNeighbourCount { uvec2 wall_neighbour_count[]; };

void main() {
  if (state.converged != 0u) return;  // uniform across the dispatch
  uint k = global_index();
  if (k >= pc.n) return;
  uint b = wall_list[k];
  real4 w = wall[b];
  real3 xb = boundary_position[b].xyz;
  real3 vb = real3(0.0);
  if (BODIES_MOVE == 1u) vb = boundary_velocity[b].xyz;  // a moving body's (a branch: bound only then)
  precise real rate = 0.0;
  LISTED_NEIGHBOUR_LOOP_BEGIN(wall_neighbours, wall_neighbour_count, k, 0u, xb, position, cell_start, cell_end)
    if (position[j].w != 0.0) rate += P.mass * dot(vb - velocity[j].xyz, kernel_grad(r, sqrt(r2)));
  LISTED_NEIGHBOUR_LOOP_END
  real dt = push_dt();
  real kb = (pc.flags & FLAG_DIVERGENCE) != 0u ? max(rate, 0.0) * w.y / dt
                                               : max(w.x + dt * rate - P.rest_density, 0.0) * w.y / (dt * dt);
  wall_kappa[b] = finite(kb) ? kb : 0.0;
}
