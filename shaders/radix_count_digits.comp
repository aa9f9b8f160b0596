#version 450
// Radix sort of the grid, digit pass step 1 of 3 (LSD radix sort; Satish, Harris & Garland 2009,
// with one invocation per tile): invocation t counts the digit (bin >> pc.digit_shift) & (2^pc.digit_bits - 1),
// bin = counting_bin(key), of the RADIX_TILE pairs of its tile into its own column of
// digit_count[digit * tiles + t] (cleared before): digit-major, so that one exclusive scan gives
// each (digit, tile) its first output slot. No atomics, no shared memory, no barrier.
#define VKSPH_PUSH RadixDigitPush
#include "shaders/glsl/common.glsl"

layout(constant_id = SPEC_RADIX_TILE) const uint RADIX_TILE = 64u;

layout(std430, binding = B_RADIX_IN) readonly buffer In { uvec2 pairs_in[]; };
layout(std430, binding = B_RADIX_COUNTS) buffer Counts { uint digit_count[]; };

void main() {
  uint tiles = (pc.n + RADIX_TILE - 1u) / RADIX_TILE;
  uint t = global_index();
  if (t >= tiles) return;
  uint mask = (1u << pc.digit_bits) - 1u;
  uint end = min(pc.n, (t + 1u) * RADIX_TILE);
  for (uint i = t * RADIX_TILE; i < end; ++i) {
    uint slot = ((counting_bin(pairs_in[i].x, pc.outside_bin) >> pc.digit_shift) & mask) * tiles + t;
    digit_count[slot] += 1u;
  }
}
