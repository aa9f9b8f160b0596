#version 450
// Surfaces, step 3: the normalised SPH density f(p) = sum_j V W(|p - x_j|, r) at every point of
// the band's bricks (Zhu & Bridson 2005 use the same interpolation; f ~ 1 inside the fluid).
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"

layout(std430, binding = B_POSITION_SORTED) readonly buffer PosS { vec4 position_sorted[]; };
layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };
layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_FIELD) writeonly buffer Field { float field[]; };

void main() {
  uint g = global_index();
  if (g >= pc.n) return;
  uint b = g / SURFACE_BRICK_POINTS;
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + brick_local(g % SURFACE_BRICK_POINTS);
  vec3 p = S.origin.xyz + vec3(ip) * S.cell_size;
  precise float f = 0.0;
  SURFACE_NEIGHBOUR_LOOP_BEGIN(p, position_sorted, cell_start, cell_end)
    f += spline_w(sqrt(d2));
  SURFACE_NEIGHBOUR_LOOP_END
  field[g] = S.volume * f;
}
