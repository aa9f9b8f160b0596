#version 450
// The wall's own pressure field (WCSPH, boundary particles). Every wall particle b takes the density
// of the fluid around it, rho_b = sum_f m W(x_b - x_f) / phi_b, phi_b being the same sum over the
// fluid's rest lattice (rho_b = rho0 beside fluid at rest, rho(depth) beside a compressed column),
// and p_b = max(EOS(rho_b) + head_b, 0), head_b = rho0 g . (x_b - xbar_b) the hydrostatic head from
// the kernel-weighted centre xbar_b of that rest fluid down to the wall particle. Walls push, never
// pull. Writes (rho_b, p_b / rho_b^2): compute_density reads rho_b, compute_forces p_b / rho_b^2.
// p_b is a function of rho_b alone, so the wall is a set of particles with mass psi_b phi_b and
// internal energy e_b(rho_b), de_b/drho = p_b / rho^2, in the SPH Lagrangian (Monaghan 2005, sec. 3.2;
// Akinci et al. 2012: psi_b = rho0 V_b). Its gradient is the pair force of compute_forces,
// -psi_b (p_i / rho_i^2 + p_b / rho_b^2) grad W_ib: energy is conserved, and a particle beside a side
// wall is supported hydrostatically because p_b follows the column.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_REST_FLUID) readonly buffer BRest { real2 boundary_rest_fluid[]; };
layout(std430, binding = B_BOUNDARY_PRESSURE) writeonly buffer BPres { real2 boundary_pressure[]; };
layout(std430, binding = B_BOUNDARY_PRESSURED) readonly buffer BList { uint pressured[]; };

// One invocation per wall particle with phi_b > 0 (the list); the others (deep layers, obstacle
// cores: no rest fluid within reach) keep (rho0, 0), written once at setup.
void main() {
  uint k = global_index();
  if (k >= pc.n) return;
  uint b = pressured[k];
  real phi = boundary_rest_fluid[b].x, head = boundary_rest_fluid[b].y;
  real3 xb = boundary_position[b].xyz;
  precise real sum = 0.0;
  NEIGHBOUR_LOOP_BEGIN(xb, position, cell_start, cell_end)
    if (position[j].w != 0.0) sum += kernel_w(sqrt(r2));
  NEIGHBOUR_LOOP_END
  real rho = P.mass * sum / phi;
  real p = rho > 0.0 ? max(eos_pressure(rho) + head, 0.0) : 0.0;
  boundary_pressure[b] = real2(rho, p > 0.0 ? p / (rho * rho) : 0.0);
}
