#version 450
// Exclusive prefix sum, step 3 of 3: add each block's scanned offset to its elements.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_DATA) buffer Data { uint data[]; };
layout(std430, binding = B_BLOCKS) readonly buffer Blocks { uint blocks[]; };

void main() {
  uint i = global_index();
  if (i < pc.n) data[i] += blocks[group_index()];
}
