#version 450
// Array A of the sorted grid: the cell key of every particle (floor, dense over the grid),
// and the (key, index) pairs to sort, padded to pc.pair_count (a power of two for the bitonic sort) with KEY_OUTSIDE.
// Particles outside the grid (or lost, w = 0) get KEY_OUTSIDE and are counted per face.
#define VKSPH_PUSH HashPush
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { real4 position[]; };
layout(std430, binding = B_CELL_KEY) writeonly buffer Keys { uint cell_key_out[]; };
layout(std430, binding = B_PAIRS) writeonly buffer Pairs { uvec2 pairs[]; };
layout(std430, binding = B_STATS) buffer StatsBuf { Stats stats; };

void main() {
  uint i = global_index();
  if (i >= pc.pair_count) return;
  uint key = KEY_OUTSIDE;
  if (i < pc.n) {
    real4 x = position[i];
    if (x.w != 0.0) {
      ivec3 c = cell_of(x.xyz);
      ivec3 dims = ivec3(P.grid_dim_x, P.grid_dim_y, P.grid_dim_z);
      for (int a = 0; a < int(DIMENSION); ++a) {
        if (is_periodic(uint(a))) continue;
        if (c[a] < 0) atomicAdd(stats.outside_low[a], 1u);
        else if (c[a] >= dims[a]) atomicAdd(stats.outside_high[a], 1u);
      }
      cell_key(c, key);
    }
    cell_key_out[i] = key;
  }
  pairs[i] = uvec2(key, i);
}
