#version 450
// Maximum of pc.n floats, step 2 of 2: one workgroup folds the pc.n block maxima into blocks[0]
// (-inf when there were none).
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_BLOCKS) buffer Blocks { float blocks[]; };

shared float s[gl_WorkGroupSize.x];

void main() {
  uint t = gl_LocalInvocationID.x;
  float m = uintBitsToFloat(0xff800000u);
  for (uint i = t; i < pc.n; i += gl_WorkGroupSize.x) m = max(m, blocks[i]);
  s[t] = m;
  barrier();
  for (uint half_ = gl_WorkGroupSize.x / 2u; half_ > 0u; half_ >>= 1) {
    if (t < half_) s[t] = max(s[t], s[t + half_]);
    barrier();
  }
  if (t == 0u) blocks[0] = s[0];
}
