#version 450
// Guard and time-step statistics, step 2 of 2: one workgroup folds the pc.n partials in a fixed
// order into the stats block (the atomically set guard fields are left alone).
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PARTIALS) readonly buffer Parts { StatsPartial partials[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

#include "shaders/glsl/stats_fold.glsl"

void main() {
  StatsValue mine = stats_empty();
  for (uint k = gl_LocalInvocationID.x; k < pc.n; k += gl_WorkGroupSize.x) {
    StatsPartial p = partials[k];
    mine = stats_combine(mine, StatsValue(uintBitsToFloat(p.max_speed2_bits), uintBitsToFloat(p.max_accel2_bits),
                                          uintBitsToFloat(p.max_compression_bits), p.max_compression_id,
                                          p.sum_compression, p.kinetic_energy, p.potential_energy, p.active_count));
  }
  StatsValue r = stats_fold(mine);
  if (gl_LocalInvocationID.x == 0u) {
    stats.max_speed2_bits = floatBitsToUint(r.v2);
    stats.max_accel2_bits = floatBitsToUint(r.a2);
    stats.max_compression_bits = floatBitsToUint(r.c);
    stats.max_compression_id = r.cid;
    stats.sum_compression = r.csum;
    stats.kinetic_energy = r.ke;
    stats.potential_energy = r.pe;
    stats.active_count = r.n;
  }
}
