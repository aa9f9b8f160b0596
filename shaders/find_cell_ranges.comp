#version 450
// Array C of the sorted grid: first (cell_start) and one-past-last (cell_end) sorted index of
// every non-empty cell; cell_start was cleared to CELL_EMPTY before.
#include "shaders/glsl/common.glsl"

layout(std430, binding = B_PAIRS) readonly buffer Pairs { uvec2 pairs[]; };
layout(std430, binding = B_CELL_START) writeonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) writeonly buffer End { uint cell_end[]; };

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  uint key = pairs[i].x;
  if (key == KEY_OUTSIDE) return;
  if (i == 0u || pairs[i - 1u].x != key) cell_start[key] = i;
  if (i == pc.n - 1u || pairs[i + 1u].x != key) cell_end[key] = i + 1u;
}
