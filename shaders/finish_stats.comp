#version 450
// Guard and time-step statistics, step 2 of 2: one workgroup folds the pc.n partials in a fixed
// order into the stats block (the atomically set guard fields are left alone).
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PARTIALS) readonly buffer Parts { StatsPartial partials[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

shared float s_v2[gl_WorkGroupSize.x];
shared float s_a2[gl_WorkGroupSize.x];
shared float s_c[gl_WorkGroupSize.x];
shared uint s_cid[gl_WorkGroupSize.x];
shared float s_csum[gl_WorkGroupSize.x];
shared float s_ke[gl_WorkGroupSize.x];
shared float s_pe[gl_WorkGroupSize.x];
shared uint s_n[gl_WorkGroupSize.x];

void main() {
  uint t = gl_LocalInvocationID.x;
  float v2 = 0.0, a2 = 0.0, c = 0.0, csum = 0.0, ke = 0.0, pe = 0.0;
  uint cid = NO_PARTICLE, n = 0u;
  for (uint k = t; k < pc.n; k += gl_WorkGroupSize.x) {
    StatsPartial p = partials[k];
    v2 = max(v2, uintBitsToFloat(p.max_speed2_bits));
    a2 = max(a2, uintBitsToFloat(p.max_accel2_bits));
    float pc_ = uintBitsToFloat(p.max_compression_bits);
    if (pc_ > c || (pc_ == c && p.max_compression_id < cid)) { c = pc_; cid = p.max_compression_id; }
    csum += p.sum_compression;
    ke += p.kinetic_energy;
    pe += p.potential_energy;
    n += p.active_count;
  }
  s_v2[t] = v2; s_a2[t] = a2; s_c[t] = c; s_cid[t] = cid; s_csum[t] = csum; s_ke[t] = ke; s_pe[t] = pe; s_n[t] = n;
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
    stats.max_speed2_bits = floatBitsToUint(s_v2[0]);
    stats.max_accel2_bits = floatBitsToUint(s_a2[0]);
    stats.max_compression_bits = floatBitsToUint(s_c[0]);
    stats.max_compression_id = s_cid[0];
    stats.sum_compression = s_csum[0];
    stats.kinetic_energy = s_ke[0];
    stats.potential_energy = s_pe[0];
    stats.active_count = s_n[0];
  }
}
