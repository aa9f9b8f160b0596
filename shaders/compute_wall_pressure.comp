#version 450
// The wall's own pressure field (WCSPH, boundary particles). Every wall particle b takes the density
// of the fluid around it. With S = sum_f m W(x_b - x_f) and phi_b the same sum over the fluid's rest
// lattice (/ rho0): in the hydrostatic range, S / phi_b <= rho_h (the densest fluid at rest),
// rho_b = S / phi_b (rho_b = rho0 beside fluid at rest, rho(depth) beside a compressed column);
// beyond it rho_b = rho_h + (S - phi_b rho_h), the density a fluid particle in b's place would have
// with the rest of its kernel at rho_h. So an impact's compression counts as it does in the fluid,
// not amplified by 1/phi_b (6-8x at a flat wall, 43x at a corner particle, phi 0.023; unbounded, one
// fluid particle 0.71 dx away gave rho_b ~ 10 rho0, issue #16). p_b = max(EOS(rho_b) + head_b, 0),
// head_b = rho0 g . (x_b - xbar_b) the hydrostatic head from the kernel-weighted centre xbar_b of that
// rest fluid down to the wall particle. Walls push, never pull.
// rho_b is a function of S alone, so the wall is a set of particles with mass psi_b phi_b and internal
// energy e_b(rho_b), de_b/drho = p_b / rho^2, in the SPH Lagrangian (Monaghan 2005, sec. 3.2; Akinci
// et al. 2012: psi_b = rho0 V_b); its gradient is the pair force of compute_forces,
// -psi_b (p_i / rho_i^2 + s_b p_b / rho_b^2) grad W_ib, s_b = (phi_b / m) drho_b/dS (1 in the
// hydrostatic range, phi_b beyond): energy is conserved, and a particle beside a side wall is
// supported hydrostatically because p_b follows the column. Writes (clamp(rho_b, rho0, rho_h),
// s_b p_b / rho_b^2): compute_density reads the first (the wall stands in for fluid at most as dense
// as fluid at rest can be), compute_forces the second.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_BOUNDARY_POSITION) readonly buffer BPos { real4 boundary_position[]; };
layout(std430, binding = B_BOUNDARY_REST_FLUID) readonly buffer BRest { real4 boundary_rest_fluid[]; };
layout(std430, binding = B_BOUNDARY_PRESSURE) writeonly buffer BPres { real2 boundary_pressure[]; };
layout(std430, binding = B_BOUNDARY_PRESSURED) readonly buffer BList { uint pressured[]; };
layout(std430, binding = B_BOUNDARY_ID) readonly buffer BIds { uint boundary_id[]; };  // BODIES_MOVE
// Turning bodies (BODIES_TURN, bound only then): rho0 (x_b - xbar_b) at rest, the body of each
// particle (reference w) and its pose.
layout(constant_id = SPEC_BODIES_TURN) const uint BODIES_TURN = 0u;
struct BodyMotion { VKSPH_BODY_MOTION_FIELDS(real4) };
layout(std430, binding = B_BODY_REST_OFFSET) readonly buffer BOffset { real4 rest_offset[]; };
layout(std430, binding = B_BODY_REFERENCE) readonly buffer Ref { real4 reference[]; };
layout(std430, binding = B_BODY_MOTION) readonly buffer Motion { BodyMotion motion[]; };

// One invocation per wall particle with phi_b > 0 (the list); the others (deep layers, obstacle
// cores: no rest fluid within reach) keep (rho0, 0), written once at setup. With moving bodies
// (BODIES_MOVE) the boundary is re-sorted every step: one invocation per boundary particle, its rest
// fluid read by its make_boundary index (phi_b, head_b as at rest, carried with the body: the rest
// fluid around a body particle moves with the body; exact for a translation along the walls it
// touches), and those without rest fluid write (rho0, 0). A turning body (BODIES_TURN) turns its rest
// fluid with it: head_b = g . R (rho0 (x_b - xbar_b)) with the body's rotation R now (phi_b is the
// same in the body's frame), exact for a body turning in fluid it does not leave.
void main() {
  uint k = global_index();
  if (k >= pc.n) return;
  uint b = k, at = k;  // branches, not selects: each list is bound only under its constant
  if (BODIES_MOVE == 1u) at = boundary_id[k];
  else b = at = pressured[k];
  real4 rest = boundary_rest_fluid[at];
  real phi = rest.x, head = rest.y, rho_h = rest.z;
  if (BODIES_TURN == 1u) {
    uint body = uint(reference[at].w);
    if (body > 0u) {
      BodyMotion m = motion[body - 1u];
      real3 o = rest_offset[at].xyz;
      head = dot(P.gravity.xyz, real3(dot(m.rotation_x.xyz, o), dot(m.rotation_y.xyz, o), dot(m.rotation_z.xyz, o)));
    }
  }
  if (BODIES_MOVE == 1u && phi <= 0.0) {
    boundary_pressure[b] = real2(P.rest_density, 0.0);
    return;
  }
  real3 xb = boundary_position[b].xyz;
  precise real sum = 0.0;
  NEIGHBOUR_LOOP_BEGIN(xb, position, cell_start, cell_end)
    if (position[j].w != 0.0) sum += kernel_w(sqrt(r2));
  NEIGHBOUR_LOOP_END
  real rho = P.mass * sum / phi, slope = 1.0;
  if (rho > rho_h) {
    slope = phi;
    rho = rho_h + (rho - rho_h) * phi;
  }
  real p = rho > 0.0 ? max(eos_pressure(rho) + head, 0.0) : 0.0;
  boundary_pressure[b] = real2(clamp(rho, P.rest_density, rho_h), p > 0.0 ? slope * p / (rho * rho) : 0.0);
}
