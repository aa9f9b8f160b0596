// Included by every pass after #version: the contract, precision, indexing helpers.
#extension GL_GOOGLE_include_directive : require
#include "shaders/shared/contract.h"

layout(local_size_x_id = 0) in;
// The pass's push constants `pc`: its family's struct in the contract, StepPush unless the shader
// defines VKSPH_PUSH to another one's name before including this file.
#ifndef VKSPH_PUSH
#define VKSPH_PUSH StepPush
#define VKSPH_STEP_PUSH 1
#endif
layout(push_constant) uniform PushBlock { VKSPH_PUSH pc; };

#if VKSPH_FP64
#define real double
#define real2 dvec2
#define real3 dvec3
#define real4 dvec4
#else
#define real float
#define real2 vec2
#define real3 vec3
#define real4 vec4
#endif

// The step's dt in the pipeline's precision (StepPush passes only).
#ifdef VKSPH_STEP_PUSH
#if VKSPH_FP64
real push_dt() { return packDouble2x32(uvec2(pc.dt_lo, pc.dt_hi)); }
#else
real push_dt() { return pc.dt; }
#endif
#endif

// Linear invocation index over a 2D grid of workgroups (more groups than one dimension allows).
uint global_index() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
uint group_index() { return gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x; }

// Counting and radix sorts of the grid: the bin of a cell key (particles outside the grid go to the
// extra last bin, outside_bin = the cell count).
uint counting_bin(uint key, uint outside_bin) { return key == KEY_OUTSIDE ? outside_bin : key; }
