#version 450
// PCISPH, step 4: the pressure acceleration at the positions of time t with the corrected pressures
// and predicted densities, a_p = -sum_j m (p_i/rho_i^2 + p_j/rho_j^2) grad W_ij, and the walls by
// Akinci et al. 2012's single term -sum_b psi_b p_i/rho_i^2 grad W_ib (eq. 10), the response that the
// predicted density (rho0 V_b) and delta assume (a mirrored p_b = p_i in the pair doubles it and the
// loop diverges at corners, issue #16). Recorded before pcisph_finish_error, so the converging
// iteration's force is the one used.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_PRESSURE) readonly buffer Pres { real pressure[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_PRESSURE_ACCEL) writeonly buffer PAcc { real4 pressure_accel[]; };
layout(std430, binding = B_SOLVER_STATE) readonly buffer State { LoopState state; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };
layout(std430, binding = B_PCISPH_WALL_PRESSURE) readonly buffer WallPressure { real2 wall_pressure[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n || state.converged != 0u) return;
  real4 xi = position[i];
  if (xi.w == 0.0) {
    pressure_accel[i] = real4(0.0);
    return;
  }
  real rhoi = density[i];
  real pi_rho2 = pressure[i] / (rhoi * rhoi);
  precise real3 a = real3(0.0);
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi.xyz, position, cell_start, cell_end)
    if (j != i) {
      real rhoj = density[j];
      a -= P.mass * (pi_rho2 + pressure[j] / (rhoj * rhoj)) * kernel_grad(r, sqrt(r2));
    }
  PARTICLE_NEIGHBOUR_LOOP_END
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    real psi = P.rest_density * P.boundary_volume;
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      // with a wall constraint, the wall particle's own pressure too (pcisph_wall_pressure)
      real s = psi * pi_rho2;
      if (WALL_CONSTRAINT == 1u) s += P.mass * wall_pressure[j].y;
      a -= s * kernel_grad(r, sqrt(r2));
    PARTICLE_NEIGHBOUR_LOOP_END
  }
  if (DIMENSION == 2u) a.z = 0.0;
  if (!finite3(a)) {
    atomicOr(stats.bad_pass, BAD_PCISPH);
    atomicMin(stats.bad_id, id[i]);
    a = real3(0.0);
  }
  pressure_accel[i] = real4(a, 0.0);
}
