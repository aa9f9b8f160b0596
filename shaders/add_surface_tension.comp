#version 450
// Adds the continuum surface force (fluid.surface_tension_model = "csf") to compute_forces'
// acceleration: a_i += sigma kappa_i grad c_i / (rho_i C_i) on the surface particles
// (shaders/glsl/surface_tension.glsl; Brackbill, Kothe & Zemach 1992, eq. 17). With PAIR_ADHESION
// (fluid.adhesion = beta > 0) also the walls' adhesion of Akinci, Akinci & Teschner 2013, eq. 6, every
// fluid particle drawn to the boundary particles b within the support H,
//   a_i = -beta sum_b Psi_b A(|x_ib|) x_ib / |x_ib|,  Psi_b = rho0 V_b (Akinci et al. 2012),
// A(r) = 0.007 / H^3.25 (-4 r^2 / H + 6 r - 2 H)^(1/4) for H/2 < r <= H, else 0 (eq. 7; 2D: / H^2.25).
// Gather only.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_COLOUR_GRADIENT) readonly buffer Colour { real4 colour_gradient[]; };
layout(std430, binding = B_ACCELERATION) buffer Acc { real4 acceleration[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_CELL_START) readonly buffer BStart { uint boundary_cell_start[]; };
layout(std430, binding = B_BOUNDARY_CELL_END) readonly buffer BEnd { uint boundary_cell_end[]; };
layout(constant_id = SPEC_PAIR_FORCES) const uint PAIR_FORCES = 0u;
layout(std430, binding = B_PAIR_FORCES) readonly buffer PairForces { real4 pair_forces; };  // PAIR_FORCES != 0
const bool ADHESION = (PAIR_FORCES & PAIR_ADHESION) != 0u;
#include "shaders/glsl/surface_tension.glsl"

// Akinci, Akinci & Teschner 2013, eq. 7, without its normalisation (in pair_forces.z, times beta).
real adhesion_kernel_shape(real r) {
  real H = P.support;
  if (2.0 * r <= H || r > H) return 0.0;
  return sqrt(sqrt(max(-4.0 * r * r / H + 6.0 * r - 2.0 * H, 0.0)));
}

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  real4 xi = position[i];
  if (xi.w == 0.0) return;
  real rhoi = density[i];
  real3 a = real3(0.0);
  bool adds = false;
  if (SURFACE_TENSION == SURFACE_TENSION_CSF) {
    SurfaceTension st = surface_tension_begin(i, rhoi);
    if (st.surface) {
      NEIGHBOUR_LOOP_BEGIN(xi.xyz, position, cell_start, cell_end)
        if (j != i) surface_tension_add(st, j, r, sqrt(r2));
      NEIGHBOUR_LOOP_END
      a = surface_tension_acceleration(st, i, rhoi);
      adds = true;
    }
  }
  if (ADHESION && BOUNDARY == BOUNDARY_PARTICLES && P.boundary_count > 0u) {
    // eq. 6 over the boundary particles: -beta Psi_b A(r) r / |r|
    precise real3 a_w = real3(0.0);
    NEIGHBOUR_LOOP_BEGIN(xi.xyz, boundary_position, boundary_cell_start, boundary_cell_end)
      real rlen = sqrt(r2);
      if (rlen > 0.0) a_w -= adhesion_kernel_shape(rlen) / rlen * r;
    NEIGHBOUR_LOOP_END
    a += pair_forces.z * P.rest_density * P.boundary_volume * a_w;
    adds = true;
  }
  if (!adds) return;
  if (DIMENSION == 2u) a.z = 0.0;
  if (!finite3(a)) {
    atomicOr(stats.bad_pass, BAD_FORCES);
    atomicMin(stats.bad_id, id[i]);
  }
  acceleration[i].xyz += a;
}
