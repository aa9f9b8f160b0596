#version 450
// rho_i = sum_j m W(r_ij) over fluid neighbours (self included) + sum_b rho_b V_b W(r_ib) over
// boundary particles (Akinci et al. 2012, eq. 5), then p_i from the equation of state. With
// WALL_DENSITY_OWN (WCSPH) the wall stands in for fluid at its own density rho_b (compute_wall_pressure,
// the fluid around it) bounded to [rho0, rho_h], rho_h the densest fluid at rest (the foot of the
// highest column), so hydrostatically compressed fluid is not short of density beside a wall and an
// impact's compression stays out of this sum (it is outside the Lagrangian); with WALL_DENSITY_REST
// (PCISPH, DFSPH) it stands in for rho0, as the solver's predicted density does.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_BOUNDARY_PRESSURE) readonly buffer BPres { real2 boundary_pressure[]; };
layout(std430, binding = B_DENSITY) writeonly buffer Dens { real density[]; };
layout(std430, binding = B_PRESSURE) buffer Pres { real pressure[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  if (xi.w == 0.0) {
    density[i] = P.rest_density;
    pressure[i] = 0.0;
    return;
  }
  precise real rho = 0.0;
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi.xyz, position, cell_start, cell_end)
    rho += P.mass * kernel_w(sqrt(r2));
  PARTICLE_NEIGHBOUR_LOOP_END
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    // own field: sum_b rho_b W (rho_b already bounded), then V_b times it; rest: sum_b W, then rho0 V_b times it
    const bool own = WALL_DENSITY == WALL_DENSITY_OWN;
    precise real rho_w = 0.0;
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      real w = kernel_w(sqrt(r2));
      rho_w += own ? boundary_pressure[j].x * w : w;
    PARTICLE_NEIGHBOUR_LOOP_END
    rho += (own ? 1.0 : P.rest_density) * P.boundary_volume * rho_w;
  }
  real p = pressure_of(rho);
  if (!finite(rho) || !finite(p)) {
    atomicOr(stats.bad_pass, BAD_DENSITY);
    atomicMin(stats.bad_id, id[i]);
  }
  density[i] = rho;
  // a solver that owns the pressure (PCISPH's loop) gets the EOS pressure only in the initial frame
  if (EOS_PRESSURE == 1u || (pc.flags & FLAG_EOS_PRESSURE) != 0u) pressure[i] = p;
}
