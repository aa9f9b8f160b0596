#version 450
// Radix sort of the grid, digit pass step 3 of 3 (after the exclusive scan of radix_count_digits):
// invocation t walks its tile in index order and sends each pair to its (digit, tile) slot, which
// it then advances, so the pass is stable and the sort ends in (key, index) order: the bitonic
// sort's bits. The cost per pair is constant, whatever the cells' occupancy.
#define VKSPH_PUSH RadixDigitPush
#include "shaders/glsl/common.glsl"

layout(constant_id = SPEC_RADIX_TILE) const uint RADIX_TILE = 64u;

layout(std430, binding = B_RADIX_IN) readonly buffer In { uvec2 pairs_in[]; };
layout(std430, binding = B_RADIX_COUNTS) buffer Offsets { uint digit_offset[]; };
layout(std430, binding = B_RADIX_OUT) writeonly buffer Out { uvec2 pairs_out[]; };

void main() {
  uint tiles = (pc.n + RADIX_TILE - 1u) / RADIX_TILE;
  uint t = global_index();
  if (t >= tiles) return;
  uint mask = (1u << pc.digit_bits) - 1u;
  uint end = min(pc.n, (t + 1u) * RADIX_TILE);
  for (uint i = t * RADIX_TILE; i < end; ++i) {
    uvec2 pair = pairs_in[i];
    uint slot = ((counting_bin(pair.x, pc.outside_bin) >> pc.digit_shift) & mask) * tiles + t;
    uint at = digit_offset[slot];
    digit_offset[slot] = at + 1u;
    pairs_out[at] = pair;
  }
}
