#version 450
// Guard and time-step statistics, step 1 of 2: per workgroup maxima of |v|^2, |a|^2 and the
// compression max(rho/rho0 - 1, 0) (with its particle), ordered sums of compression and energy.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_VELOCITY) readonly buffer Vel { real4 velocity[]; };
layout(std430, binding = B_ACCELERATION) readonly buffer Acc { real4 acceleration[]; };
layout(std430, binding = B_DENSITY) readonly buffer Dens { real density[]; };
layout(std430, binding = B_ID) readonly buffer Ids { uint id[]; };
layout(std430, binding = B_PARTIALS) writeonly buffer Parts { StatsPartial partials[]; };

shared float s_v2[gl_WorkGroupSize.x];
shared float s_a2[gl_WorkGroupSize.x];
shared float s_c[gl_WorkGroupSize.x];
shared uint s_cid[gl_WorkGroupSize.x];
shared float s_csum[gl_WorkGroupSize.x];
shared float s_ke[gl_WorkGroupSize.x];
shared float s_pe[gl_WorkGroupSize.x];
shared uint s_n[gl_WorkGroupSize.x];

void main() {
  uint i = global_index();
  uint t = gl_LocalInvocationID.x;
  float v2 = 0.0, a2 = 0.0, c = 0.0, ke = 0.0, pe = 0.0;
  uint cid = NO_PARTICLE, n = 0u;
  if (i < pc.n && position[i].w != 0.0) {
    real3 v = velocity[i].xyz;
    real3 a = acceleration[i].xyz;
    v2 = float(dot(v, v));
    a2 = float(dot(a, a));
    c = float(max(density[i] / P.rest_density - 1.0, 0.0));
    cid = id[i];
    ke = float(0.5 * P.mass * dot(v, v));
    pe = float(-P.mass * dot(P.gravity.xyz, position[i].xyz));
    n = 1u;
  }
  s_v2[t] = v2; s_a2[t] = a2; s_c[t] = c; s_cid[t] = cid; s_csum[t] = c; s_ke[t] = ke; s_pe[t] = pe; s_n[t] = n;
  barrier();
  for (uint h = gl_WorkGroupSize.x / 2u; h > 0u; h >>= 1) {
    if (t < h) {
      s_v2[t] = max(s_v2[t], s_v2[t + h]);
      s_a2[t] = max(s_a2[t], s_a2[t + h]);
      if (s_c[t + h] > s_c[t] || (s_c[t + h] == s_c[t] && s_cid[t + h] < s_cid[t])) {
        s_c[t] = s_c[t + h];
        s_cid[t] = s_cid[t + h];
      }
      s_csum[t] += s_csum[t + h];
      s_ke[t] += s_ke[t + h];
      s_pe[t] += s_pe[t + h];
      s_n[t] += s_n[t + h];
    }
    barrier();
  }
  if (t == 0u) {
    StatsPartial p;
    p.max_speed2_bits = floatBitsToUint(s_v2[0]);
    p.max_accel2_bits = floatBitsToUint(s_a2[0]);
    p.max_compression_bits = floatBitsToUint(s_c[0]);
    p.max_compression_id = s_cid[0];
    p.sum_compression = s_csum[0];
    p.kinetic_energy = s_ke[0];
    p.potential_energy = s_pe[0];
    p.active_count = s_n[0];
    partials[group_index()] = p;
  }
}
