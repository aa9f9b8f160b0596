#version 450
// Acceleration of every fluid particle: gravity, the symmetric pressure force
// -sum_j m (p_i/rho_i^2 + p_j/rho_j^2) grad W (Monaghan 1992), boundary particles (Akinci et al.
// 2012, eq. 10, with the wall's own pressure p_b of compute_wall_pressure), and the scene's viscosity:
// laminar (Morris, Fox & Zhu 1997, eq. 8; walls no-slip), artificial (Monaghan 1992, Pi_ij; walls
// free-slip unless WALL_FRICTION),
// or Muller et al. 2003 (viscosity-kernel Laplacian); surface tension as the cohesion term of
// Becker & Teschner 2007 (eq. 7) with kappa = sigma / (rho0 h^3): a_i -= kappa sum_j V_j (x_i - x_j) W
// (not calibrated against the Laplace pressure). Gather only, no atomics. Without PRESSURE_FORCE the
// pressure term is left to the solver (PCISPH: pcisph_pressure_force). TRANSPORT_VELOCITY: the extra
// stress of Adami et al. 2013 (shaders/glsl/transport_velocity.glsl).
// ARTIFICIAL_PRESSURE (fluid.artificial_pressure): Monaghan 2000's term R f^n added to the pair's
// p_i/rho_i^2 + p_j/rho_j^2 (eq. 4.5; f = W(r)/W(dx), eq. 4.4; n = 4), with R = eps |p_EOS(0)| / rho0^2
// held constant and f^n reduced by 1 and cut at 0, so that it pushes only pairs closer than dx and is
// the gradient of a pair potential (energy is conserved): it keeps particles the clamp leaves without
// pressure (p >= 0 below rho0) from passing through one another.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"
#include "shaders/glsl/neighbour_lists.glsl"
#include "shaders/glsl/transport_velocity.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_VELOCITY) readonly buffer Vel { real4 velocity[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_PRESSURE) readonly buffer Pres { real pressure[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(std430, binding = B_BOUNDARY_PRESSURE) readonly buffer BPres { real2 boundary_pressure[]; };
layout(std430, binding = B_BOUNDARY_VELOCITY) readonly buffer BVel { real4 boundary_velocity[]; };  // BODIES_MOVE
layout(std430, binding = B_ACCELERATION) writeonly buffer Acc { real4 acceleration[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };
layout(constant_id = SPEC_PAIR_FORCES) const uint PAIR_FORCES = 0u;
layout(std430, binding = B_PAIR_FORCES) readonly buffer PairForces { real4 pair_forces; };  // PAIR_FORCES != 0
const bool ARTIFICIAL_PRESSURE = (PAIR_FORCES & PAIR_ARTIFICIAL_PRESSURE) != 0u;

// Monaghan 2000's R f^n of the pair, n = 4, less R and cut at 0 (zero at r >= dx).
real repulsive_core(real rlen) {
  real f = kernel_w(rlen) * pair_forces.y;
  real f2 = f * f;
  return pair_forces.x * max(f2 * f2 - 1.0, 0.0);
}

// Viscous acceleration on i from one neighbour (velocity difference vij = v_i - v_j).
real3 viscous(real3 r, real rlen, real3 vij, real mj, real rhoi, real rhoj) {
  real h = 0.5 * P.support;
  real eta2 = 0.01 * h * h;
  if (VISCOSITY == VISCOSITY_LAMINAR) {
    real dw = kernel_dw(rlen);
    return mj * P.viscosity * (rhoi + rhoj) / (rhoi * rhoj) * (rlen * dw) / (rlen * rlen + eta2) * vij;
  } else if (VISCOSITY == VISCOSITY_ARTIFICIAL) {
    real vr = dot(vij, r);
    if (vr >= 0.0) return real3(0.0);
    real mu = h * vr / (rlen * rlen + eta2);
    real pi_ij = -P.artificial_alpha * P.speed_of_sound * mu / (0.5 * (rhoi + rhoj));
    return -mj * pi_ij * kernel_grad(r, rlen);
  } else if (VISCOSITY == VISCOSITY_MULLER2003) {
    return -P.viscosity * mj / rhoj * vij * kernel_lap_visc(rlen);
  }
  return real3(0.0);
}

// No slip at the wall face, not at the first wall layer: the wall particle's velocity is extrapolated,
// v_b = -(d_b / d_i) v_i, so v_i - v_b = beta v_i, beta = min(1 + d_b / d_i, 1.5) (Morris, Fox & Zhu
// 1997, eq. 30); d_b, d_i are the distances of the wall and fluid particles from the domain face.
// Obstacle particles (inside the domain) keep beta = 1.
real no_slip_factor(real3 xi, real3 xb) {
  real beta = 1.0;
  for (int a = 0; a < int(DIMENSION); ++a) {
    if (is_periodic(uint(a))) continue;
    real lo = P.domain_min[a], hi = P.domain_max[a], db = 0.0, di = 0.0;
    if (xb[a] < lo) { db = lo - xb[a]; di = xi[a] - lo; }
    else if (xb[a] > hi) { db = xb[a] - hi; di = hi - xi[a]; }
    else continue;
    beta = max(beta, di > 0.0 ? min(1.0 + db / di, 1.5) : 1.5);
  }
  return beta;
}

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  if (xi.w == 0.0) {
    acceleration[i] = real4(0.0);
    return;
  }
  real3 vi = velocity[i].xyz;
  real rhoi = density[i];
  real pi_rho2 = pressure[i] / (rhoi * rhoi);
  precise real3 a_p = real3(0.0);
  precise real3 a_v = real3(0.0);
  real3 di = real3(0.0);  // v~ - v
  if (TRANSPORT_VELOCITY == 1u) di = transport_offset(i);
  PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 0u, xi.xyz, position, cell_start, cell_end)
    if (j != i) {
      real rlen = sqrt(r2);
      real rhoj = density[j];
      if (PRESSURE_FORCE == 1u) {
        real pij = pi_rho2 + pressure[j] / (rhoj * rhoj);
        if (ARTIFICIAL_PRESSURE) pij += repulsive_core(rlen);  // (a branch: its block is bound only then)
        a_p -= P.mass * pij * kernel_grad(r, rlen);
      }
      if (VISCOSITY != VISCOSITY_NONE) a_v += viscous(r, rlen, vi - velocity[j].xyz, P.mass, rhoi, rhoj);
      if (SURFACE_TENSION == 1u) a_v -= P.surface_tension * (P.mass / rhoj) * kernel_w(rlen) * r;
      if (TRANSPORT_VELOCITY == 1u) a_v += transport_stress(j, kernel_grad(r, rlen), rhoi, vi, di, rhoj, velocity[j].xyz);
    }
  PARTICLE_NEIGHBOUR_LOOP_END
  if (BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    // psi = rho0 V_b; p_b / rho_b^2 is the wall's own pressure field (compute_wall_pressure): the
    // gradient of the Lagrangian with the wall's internal energy, so the pair conserves energy
    real psi = P.rest_density * P.boundary_volume;
    PARTICLE_NEIGHBOUR_LOOP_BEGIN(i, 1u, xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      real rlen = sqrt(r2);
      real3 vb = real3(0.0);  // a moving body's velocity (walls: 0); a branch, not a select: unbound otherwise
      if (BODIES_MOVE == 1u) vb = boundary_velocity[j].xyz;
      if (PRESSURE_FORCE == 1u) a_p -= psi * (pi_rho2 + boundary_pressure[j].y) * kernel_grad(r, rlen);
      if (VISCOSITY == VISCOSITY_LAMINAR || VISCOSITY == VISCOSITY_MULLER2003)
        a_v += viscous(r, rlen, no_slip_factor(xi.xyz, xi.xyz - r) * vi - vb, psi, rhoi, P.rest_density);
      // artificial viscosity with the wall as fluid of mass psi at rho0 (Akinci et al. 2012, eq. 11)
      if (VISCOSITY == VISCOSITY_ARTIFICIAL && WALL_FRICTION == 1u) a_v += viscous(r, rlen, vi - vb, psi, rhoi, P.rest_density);
      if (TRANSPORT_VELOCITY == 1u) a_v += transport_stress_wall(kernel_grad(r, rlen), rhoi, vi, di);
    PARTICLE_NEIGHBOUR_LOOP_END
  }
  real3 a = P.gravity.xyz + a_p + a_v;
  if (DIMENSION == 2u) a.z = 0.0;
  if (!finite3(a)) {
    atomicOr(stats.bad_pass, BAD_FORCES);
    atomicMin(stats.bad_id, id[i]);
  }
  acceleration[i] = real4(a, 0.0);
}
