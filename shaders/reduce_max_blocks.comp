#version 450
// Maximum of pc.n floats, step 1 of 2: a tree reduction per workgroup into blocks[group].
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_DATA) readonly buffer Data { float data[]; };
layout(std430, binding = B_BLOCKS) buffer Blocks { float blocks[]; };

shared float s[gl_WorkGroupSize.x];

void main() {
  uint i = global_index();
  uint t = gl_LocalInvocationID.x;
  s[t] = i < pc.n ? data[i] : uintBitsToFloat(0xff800000u);
  barrier();
  for (uint half_ = gl_WorkGroupSize.x / 2u; half_ > 0u; half_ >>= 1) {
    if (t < half_) s[t] = max(s[t], s[t + half_]);
    barrier();
  }
  if (t == 0u) blocks[group_index()] = s[0];
}
