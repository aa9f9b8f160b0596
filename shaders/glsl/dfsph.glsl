// DFSPH (Bender & Koschier 2015, 2017): the density change rate through the sorted grid, for both
// solvers. Needs position, velocity, cell_start/end, boundary_position, boundary_cell_start/end.

#include "shaders/glsl/neighbour_lists.glsl"

// (Drho/Dt)_i = sum_j m_j (v_i - v_j) . grad W_ij + sum_b psi_b (v_i - v_b) . grad W_ib (Akinci et
// al. 2012 psi_b = rho0 V_b; v_b = 0 but on a moving body): eq. 9 of the 2015 paper with the walls' share.
layout(std430, binding = B_BOUNDARY_VELOCITY) readonly buffer BVel { real4 boundary_velocity[]; };  // BODIES_MOVE
real density_rate(uint i, real3 xi, real3 vi) {
  precise real rate = 0.0;
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi, position, cell_start, cell_end)
    if (j != i) rate += P.mass * dot(vi - velocity[j].xyz, kernel_grad(r, sqrt(r2)));
  PARTICLE_NEIGHBOUR_LOOP_END
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    real psi = P.rest_density * P.boundary_volume;
    precise real rate_b = 0.0;
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi, boundary_position, boundary_cell_start, boundary_cell_end)
      real3 vib = vi;
      if (BODIES_MOVE == 1u) vib -= boundary_velocity[j].xyz;  // (a branch: the buffer is bound only then)
      rate_b += dot(vib, kernel_grad(r, sqrt(r2)));
    PARTICLE_NEIGHBOUR_LOOP_END
    rate += psi * rate_b;
  }
  return rate;
}
