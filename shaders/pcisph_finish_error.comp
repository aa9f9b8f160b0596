#version 450
// PCISPH, step 3: one workgroup folds the compression partials in a fixed order and runs the
// loop's exit test on the device: converged once the error (max or mean compression) is at most
// eta after min_iterations, or at max_iterations (Solenthaler & Pajarola 2009, Alg. 1).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_PARTIALS) readonly buffer Parts { StatsPartial partials[]; };
layout(std430, binding = B_SOLVER_STATE) buffer State { PcisphState state; };

#include "shaders/glsl/stats_fold.glsl"

void main() {
  if (state.converged != 0u) return;
  StatsValue mine = stats_empty();
  for (uint k = gl_LocalInvocationID.x; k < pc.n; k += gl_WorkGroupSize.x) {
    StatsPartial p = partials[k];
    mine = stats_combine(mine, StatsValue(0.0, 0.0, uintBitsToFloat(p.max_compression_bits), p.max_compression_id,
                                          p.sum_compression, 0.0, 0.0, p.active_count));
  }
  StatsValue r = stats_fold(mine);
  if (gl_LocalInvocationID.x == 0u) {
    uint it = state.iterations + 1u;
    float mean = r.n > 0u ? r.csum / float(r.n) : 0.0;
    float err = P.pcisph_error_mean != 0u ? mean : r.c;
    state.iterations = it;
    state.max_error_bits = floatBitsToUint(r.c);
    state.mean_error = mean;
    bool done = (it >= P.pcisph_min_iterations && err <= float(P.pcisph_eta)) || it >= P.pcisph_max_iterations;
    state.converged = done ? 1u : 0u;
  }
}
