#version 450
// `vksph bench`'s arithmetic probe: pc.rounds rounds of 8 independent vec4 fused multiply-adds per
// invocation (64 flops a round, chains long enough to hide latency), one vec4 written so that
// nothing is optimised away: the fp32 FMA ceiling of the device.
#define VKSPH_PUSH BenchFmaPush
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_BLOCKS) writeonly buffer Dst { vec4 dst[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  vec4 x = vec4(float(i & 7u) * 1e-3), m = vec4(0.999), c = vec4(1e-4);
  vec4 a0 = x, a1 = x + 1.0, a2 = x + 2.0, a3 = x + 3.0, a4 = x + 4.0, a5 = x + 5.0, a6 = x + 6.0, a7 = x + 7.0;
  for (uint k = 0u; k < pc.rounds; ++k) {
    a0 = fma(a0, m, c), a1 = fma(a1, m, c), a2 = fma(a2, m, c), a3 = fma(a3, m, c);
    a4 = fma(a4, m, c), a5 = fma(a5, m, c), a6 = fma(a6, m, c), a7 = fma(a7, m, c);
  }
  dst[i] = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7));
}
