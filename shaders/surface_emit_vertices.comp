#version 450
// Surfaces, step 7: one vertex per crossed grid edge, owned by the edge's lower point (welded:
// every cell around the edge refers to it), placed by linear interpolation of f; the normal is
// -grad f / |grad f| from the field's central differences at the edge's ends, interpolated alike
// (as vtkMarchingCubes' normals), and the velocity (optional) is the Shepard-normalised SPH
// interpolation sum W v_j / sum W, with the anisotropic kernels when the field has them.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"
#include "shaders/glsl/surface_anisotropic.glsl"

SURFACE_NEIGHBOUR_BUFFERS
layout(std430, binding = B_VELOCITY_SORTED) readonly buffer VelS { vec4 velocity_sorted[]; };
layout(std430, binding = B_SURFACE_BRICK_COORD) readonly buffer Bricks { ivec4 brick_coord[]; };
layout(std430, binding = B_SURFACE_BRICK_NEIGHBOURS) readonly buffer Nbrs { uint brick_neighbours[]; };
layout(std430, binding = B_SURFACE_CENTRES) readonly buffer Centres { vec4 centres[]; };
layout(std430, binding = B_SURFACE_ANISOTROPY) readonly buffer Aniso { vec4 anisotropy[]; };
layout(std430, binding = B_SURFACE_FIELD) readonly buffer Field { float field[]; };
layout(std430, binding = B_SURFACE_VERTEX_SOURCE) readonly buffer Source { uint vertex_source[]; };
layout(std430, binding = B_SURFACE_VERTICES) writeonly buffer Verts { vec4 vertices[]; };
layout(std430, binding = B_SURFACE_NORMALS) writeonly buffer Normals { vec4 normals[]; };
layout(std430, binding = B_SURFACE_VERTEX_VELOCITY) writeonly buffer VVel { vec4 vertex_velocity[]; };

#include "shaders/glsl/surface_bricks.glsl"

float value_at(uint b, ivec3 l, ivec3 o) {
  uint q = point_at(b, l, o);
  return q == SURFACE_NO_BRICK ? 0.0 : field[q];
}
// Central differences of the field at point l + o (per cell).
vec3 grid_gradient(uint b, ivec3 l, ivec3 o) {
  return vec3(value_at(b, l, o + ivec3(1, 0, 0)) - value_at(b, l, o - ivec3(1, 0, 0)),
              value_at(b, l, o + ivec3(0, 1, 0)) - value_at(b, l, o - ivec3(0, 1, 0)),
              value_at(b, l, o + ivec3(0, 0, 1)) - value_at(b, l, o - ivec3(0, 0, 1)));
}

void main() {
  uint vi = global_index();
  if (vi >= pc.n) return;
  uint src = vertex_source[vi];
  uint g = src >> 2;
  int a = int(src & 3u);
  uint b = g / SURFACE_BRICK_POINTS;
  ivec3 l = brick_local(g % SURFACE_BRICK_POINTS);
  ivec3 ip = brick_coord[b].xyz * int(SURFACE_BRICK) + l;
  vec3 p = S.origin.xyz + vec3(ip) * S.cell_size;
  float f0 = field[g];
  ivec3 o = ivec3(0);
  o[a] = 1;
  uint q = point_at(b, l, o);
  float f1 = q == SURFACE_NO_BRICK ? 0.0 : field[q];
  float t = clamp((S.iso - f0) / (f1 - f0), 0.0, 1.0);
  vec3 x = p;
  x[a] += t * S.cell_size;
  // the field's central differences at both ends, interpolated like the position
  vec3 grad = mix(grid_gradient(b, l, ivec3(0)), grid_gradient(b, l, o), t);
  vec3 vsum = vec3(0.0);
  float wsum = 0.0;
  if ((S.flags & SURFACE_VELOCITY) != 0u) {
    if ((S.flags & SURFACE_ANISOTROPIC) != 0u) {
      SURFACE_BOX_LOOP_BEGIN(x - vec3(S.reach), x + vec3(S.reach))
        vec4 c = centres[j];
        vec3 d = x - c.xyz;
        if (dot(d, d) >= c.w * c.w) continue;
        vec4 g0 = anisotropy[2u * j], g1 = anisotropy[2u * j + 1u];
        float w = g0.w * unit_spline(length(apply_g(g0, g1, d)));
        vsum += w * velocity_sorted[j].xyz;
        wsum += w;
      SURFACE_BOX_LOOP_END
    } else {
      float r2 = S.support * S.support;
      SURFACE_BOX_LOOP_BEGIN(x - vec3(S.support), x + vec3(S.support))
        vec3 r = x - position_sorted[j].xyz;
        float d2 = dot(r, r);
        if (d2 >= r2) continue;
        float w = spline_w(sqrt(d2));
        vsum += w * velocity_sorted[j].xyz;
        wsum += w;
      SURFACE_BOX_LOOP_END
    }
  }
  vec3 n = -grad;
  float len = length(n);
  if (len > 0.0) n /= len;
  else { n = vec3(0.0); n[a] = f0 > f1 ? 1.0 : -1.0; }
  vertices[vi] = vec4(x, 0.0);
  normals[vi] = vec4(n, 0.0);
  if ((S.flags & SURFACE_VELOCITY) != 0u)
    vertex_velocity[vi] = vec4(wsum > 0.0 ? vsum / wsum : vec3(0.0), 0.0);
}
