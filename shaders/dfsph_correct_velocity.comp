#version 450
// DFSPH, step 2 of both solvers: v_i -= dt (sum_j m_j (kappa_i/rho_i + kappa_j/rho_j) grad W_ij +
// sum_b psi_b kappa_i/rho_i grad W_ib) (Bender & Koschier 2015, eq. 13, with Akinci et al. 2012's single
// wall term, psi_b = rho0 V_b: the response alpha_i of dfsph_compute_factor assumes; a mirrored
// kappa_b = kappa_i doubles the wall's push and the tank at rest rings, issue #16), and the step's
// kappa sum grows by kappa. FLAG_APPLY_SUM (warm start, 2017 paper): apply half the last step's sum
// instead, once, before the loop (the error pass then starts the step's sum from that half). The
// constant-density solver's sum gives the pressure a frame shows, p_i = rho_i sum kappa.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_VELOCITY) buffer Vel { real4 velocity[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_PRESSURE) writeonly buffer Pres { real pressure[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_DFSPH_KAPPA) readonly buffer Kappa { real kappa[]; };
layout(std430, binding = B_DFSPH_KAPPA_SUM) buffer KappaSum { real2 kappa_sum[]; };
layout(std430, binding = B_SOLVER_STATE) readonly buffer State { LoopState state; };
layout(std430, binding = B_DFSPH_WALL) readonly buffer Wall { real4 wall[]; };
layout(std430, binding = B_DFSPH_WALL_KAPPA) readonly buffer WallKappa { real wall_kappa[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

// The kappa this pass applies: this iteration's, or (warm start) the sum of the solver's last step.
real applied_kappa(uint j) {
  if ((pc.flags & FLAG_APPLY_SUM) == 0u) return kappa[j];
  return 0.5 * ((pc.flags & FLAG_DIVERGENCE) != 0u ? kappa_sum[j].y : kappa_sum[j].x);
}

void main() {
  bool warm = (pc.flags & FLAG_APPLY_SUM) != 0u;
  if (!warm && state.converged != 0u) return;  // uniform across the dispatch
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  if (xi.w == 0.0) return;
  real ki = applied_kappa(i) / density[i];
  precise real3 dv = real3(0.0);
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi.xyz, position, cell_start, cell_end)
    if (j != i) dv -= P.mass * (ki + applied_kappa(j) / density[j]) * kernel_grad(r, sqrt(r2));
  PARTICLE_NEIGHBOUR_LOOP_END
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    real psi = P.rest_density * P.boundary_volume;
    precise real3 g = real3(0.0);
    precise real3 gw = real3(0.0);
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      real3 gb = kernel_grad(r, sqrt(r2));
      g += gb;
      // a wall particle with a constraint of its own pushes as a fluid neighbour's kappa_j would
      if (WALL_CONSTRAINT == 1u && !warm && wall[j].x > 0.0) gw += (wall_kappa[j] / wall[j].x) * gb;
    PARTICLE_NEIGHBOUR_LOOP_END
    dv -= psi * ki * g + P.mass * gw;
  }
  real3 v = velocity[i].xyz + push_dt() * dv;
  if (DIMENSION == 2u) v.z = 0.0;
  if (!finite3(v)) {
    atomicOr(stats.bad_pass, BAD_DFSPH);
    atomicMin(stats.bad_id, id[i]);
    return;
  }
  velocity[i] = real4(v, 0.0);
  if (!warm) {
    if ((pc.flags & FLAG_DIVERGENCE) != 0u) kappa_sum[i].y += kappa[i];
    else kappa_sum[i].x += kappa[i];
  }
  if ((pc.flags & FLAG_DIVERGENCE) == 0u) pressure[i] = density[i] * kappa_sum[i].x;
}
