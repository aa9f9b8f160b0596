#version 450
// DFSPH: the factor alpha_i = rho_i / (|F + B|^2 + sum_j |m_j grad W_ij|^2) with
// F = sum_j m_j grad W_ij, B = sum_b psi_b grad W_ib (Bender & Koschier 2015, eq. 10, Akinci et al.
// 2012 psi_b = rho0 V_b; the static wall's single term of dfsph_correct_velocity makes it the exact
// Jacobi diagonal), at the positions of the grid; 0 for a particle without neighbours. Capped at
// alpha_0 of a full prototype neighbourhood (PCISPH's prototype argument, Solenthaler & Pajarola
// 2009 sec. 3.3): where the neighbourhood is deficient (a splash, a thin front, neighbours near the
// kernel's centre or edge where grad W -> 0) the diagonal is small and one Jacobi step would throw
// the neighbours (measured: the L/20 dam break's time step collapsed at t = 0.37 s; with the cap it
// runs to the end). Under-estimating alpha only under-relaxes those particles' iterations.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_DFSPH_FACTOR) writeonly buffer Factor { real factor[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  if (xi.w == 0.0) {
    factor[i] = 0.0;
    return;
  }
  precise real3 sum_grad = real3(0.0);
  precise real sum_grad2 = 0.0;
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi.xyz, position, cell_start, cell_end)
    if (j != i) {
      real3 g = P.mass * kernel_grad(r, sqrt(r2));
      sum_grad += g;
      sum_grad2 += dot(g, g);
    }
  PARTICLE_NEIGHBOUR_LOOP_END
  precise real3 wall_grad = real3(0.0);
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    real psi = P.rest_density * P.boundary_volume;
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      wall_grad += psi * kernel_grad(r, sqrt(r2));
    PARTICLE_NEIGHBOUR_LOOP_END
  }
  // i's own velocity change and its density both follow F + B; its neighbours' follow m_j grad W_ij
  real3 grad_i = sum_grad + wall_grad;
  real denominator = dot(grad_i, grad_i) + sum_grad2;
  real alpha = denominator > 0.0 ? min(density[i] / denominator, P.dfsph_alpha_max) : 0.0;
  if (!finite(alpha)) {
    atomicOr(stats.bad_pass, BAD_DFSPH);
    atomicMin(stats.bad_id, id[i]);
  }
  factor[i] = alpha;
}
