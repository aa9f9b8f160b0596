// Included by every pass after #version: the contract, precision, indexing helpers.
#extension GL_GOOGLE_include_directive : require
#include "shaders/shared/contract.h"

layout(local_size_x_id = 0) in;
layout(push_constant) uniform PushBlock { Push pc; };

#if VKSPH_FP64
#define real double
#define real2 dvec2
#define real3 dvec3
#define real4 dvec4
real push_dt() { return packDouble2x32(uvec2(pc.dt_lo, pc.dt_hi)); }
#else
#define real float
#define real2 vec2
#define real3 vec3
#define real4 vec4
real push_dt() { return pc.dt; }
#endif

// Linear invocation index over a 2D grid of workgroups (more groups than one dimension allows).
uint global_index() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
uint group_index() { return gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x; }

// Counting sort of the grid: the bin of a cell key (pc.a = cell count; particles outside the grid
// go to the extra last bin).
uint counting_bin(uint key) { return key == KEY_OUTSIDE ? pc.a : key; }
