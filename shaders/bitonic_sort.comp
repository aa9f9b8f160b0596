#version 450
// Array B of the sorted grid: pc.stages (1..3) consecutive compare-exchange stages of a bitonic sort
// (Batcher 1968) of pc.n (a power of two) (key, index) pairs: block size k = pc.block, strides
// j = pc.stride, j/2, ..., j >> (pc.stages - 1). Each invocation owns the 2^pc.stages pairs a + m d
// (d = j >> (pc.stages - 1)), which those stages compare only among themselves, in named registers
// (a dynamically indexed array is spilled to memory by llvmpipe). Ties are broken by index, so
// the order is unique and deterministic.
#define VKSPH_PUSH BitonicPush
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PAIRS) buffer Pairs { uvec2 pairs[]; };

bool ascending;

void cmpx(inout uvec2 x, inout uvec2 y) {
  bool greater = x.x > y.x || (x.x == y.x && x.y > y.y);
  if (greater == ascending) {
    uvec2 t = x;
    x = y;
    y = t;
  }
}

void main() {
  uint t = global_index();
  uint s = clamp(pc.stages, 1u, 3u);
  if (t >= pc.n >> s) return;
  uint d = pc.stride >> (s - 1u);
  uint a = 2u * pc.stride * (t / d) + (t % d);
  // Every pair of this invocation lies in one 2j-block, so one direction for all.
  ascending = (a & pc.block) == 0u;
  if (s == 1u) {
    uvec2 e0 = pairs[a], e1 = pairs[a + d];
    cmpx(e0, e1);
    pairs[a] = e0, pairs[a + d] = e1;
  } else if (s == 2u) {
    uvec2 e0 = pairs[a], e1 = pairs[a + d], e2 = pairs[a + 2u * d], e3 = pairs[a + 3u * d];
    cmpx(e0, e2), cmpx(e1, e3);  // stride 2d
    cmpx(e0, e1), cmpx(e2, e3);  // stride d
    pairs[a] = e0, pairs[a + d] = e1, pairs[a + 2u * d] = e2, pairs[a + 3u * d] = e3;
  } else {
    uvec2 e0 = pairs[a], e1 = pairs[a + d], e2 = pairs[a + 2u * d], e3 = pairs[a + 3u * d];
    uvec2 e4 = pairs[a + 4u * d], e5 = pairs[a + 5u * d], e6 = pairs[a + 6u * d], e7 = pairs[a + 7u * d];
    cmpx(e0, e4), cmpx(e1, e5), cmpx(e2, e6), cmpx(e3, e7);  // stride 4d
    cmpx(e0, e2), cmpx(e1, e3), cmpx(e4, e6), cmpx(e5, e7);  // stride 2d
    cmpx(e0, e1), cmpx(e2, e3), cmpx(e4, e5), cmpx(e6, e7);  // stride d
    pairs[a] = e0, pairs[a + d] = e1, pairs[a + 2u * d] = e2, pairs[a + 3u * d] = e3;
    pairs[a + 4u * d] = e4, pairs[a + 5u * d] = e5, pairs[a + 6u * d] = e6, pairs[a + 7u * d] = e7;
  }
}
