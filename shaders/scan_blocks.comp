#version 450
// Exclusive prefix sum, step 1 of 3: scan each workgroup's block in shared memory
// (Hillis & Steele 1986), write the block total to blocks[group].
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_DATA) buffer Data { uint data[]; };
layout(std430, binding = B_BLOCKS) buffer Blocks { uint blocks[]; };

shared uint s[2][gl_WorkGroupSize.x];

void main() {
  uint i = global_index();
  uint t = gl_LocalInvocationID.x;
  uint v = i < pc.n ? data[i] : 0u;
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
  if (i < pc.n) data[i] = s[src][t] - v;
  if (t == gl_WorkGroupSize.x - 1u) blocks[group_index()] = s[src][t];
}
