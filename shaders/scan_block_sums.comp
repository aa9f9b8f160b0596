#version 450
// Exclusive prefix sum, step 2 of 3: one workgroup scans the pc.n block totals chunk by
// chunk with a running carry; blocks[pc.n] receives the grand total.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_BLOCKS) buffer Blocks { uint blocks[]; };

shared uint s[2][gl_WorkGroupSize.x];

void main() {
  uint t = gl_LocalInvocationID.x;
  uint carry = 0u;
  for (uint base = 0u; base < pc.n; base += gl_WorkGroupSize.x) {
    uint i = base + t;
    uint v = i < pc.n ? blocks[i] : 0u;
    s[0][t] = v;
    barrier();
    uint src = 0u;
    for (uint off = 1u; off < gl_WorkGroupSize.x; off <<= 1) {
      uint x = s[src][t];
      if (t >= off) x += s[src][t - off];
      s[1u - src][t] = x;
      src = 1u - src;
      barrier();
    }
    if (i < pc.n) blocks[i] = carry + s[src][t] - v;
    carry += s[src][gl_WorkGroupSize.x - 1u];
    barrier();
  }
  if (t == 0u) blocks[pc.n] = carry;
}
