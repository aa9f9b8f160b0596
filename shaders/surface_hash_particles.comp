#version 450
// Surfaces, step 1: the key of every particle's neighbour cell (edge = support; glsl/surface.glsl),
// so the counting sort of the neighbour grid bins them in O(N) memory.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_POSITION) readonly buffer Pos { vec4 position[]; };
layout(std430, binding = B_CELL_KEY) writeonly buffer Keys { uint cell_key[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  cell_key[i] = hash_key(hash_cell_of(position[i].xyz));
}
