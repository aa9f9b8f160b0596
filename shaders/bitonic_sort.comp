#version 450
// Array B of the sorted grid: one compare-exchange stage of a bitonic sort (Batcher 1968) of
// pc.n (a power of two) (key, index) pairs; block size k = pc.a, stride j = pc.b. Ties are
// broken by index, so the order is unique and deterministic.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PAIRS) buffer Pairs { uvec2 pairs[]; };

void main() {
  uint t = global_index();
  if (t >= pc.n / 2u) return;
  uint j = pc.b;
  uint lo = 2u * j * (t / j) + (t % j);
  uint hi = lo + j;
  bool ascending = (lo & pc.a) == 0u;
  uvec2 x = pairs[lo];
  uvec2 y = pairs[hi];
  bool greater = x.x > y.x || (x.x == y.x && x.y > y.y);
  if (greater == ascending) {
    pairs[lo] = y;
    pairs[hi] = x;
  }
}
