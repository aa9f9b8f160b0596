#version 450
// One value per probe from its points' sums (sample_probe_points), into ring slot pc.ring_slot (pc.n
// probes per slot): pressure p = sum V0 p~ W / S_f and speed |sum V0 v W| / S_f (Shepard normalisation over
// the fluid alone: 0 where no fluid is within reach); height along the line from the floor, with the water
// fraction phi = clamp(S_f / (1 - S_w), 0, 1) (0 where solids fill the kernel): threshold, the lowest
// level above which phi < 1/2 (linear between the two points around the crossing), or integrated,
// sum phi dz; force, -(surface integral of p n dA) over the target's taps, sum p dA n (n into the solid).
// Points are summed in order: deterministic.
#define VKSPH_PUSH ProbeRingPush
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/particles.glsl"

layout(std430, binding = B_PROBE_POINTS) readonly buffer Points { real4 probe_points[]; };
layout(std430, binding = B_PROBE_POINT_VALUES) readonly buffer Values { real4 point_values[]; };
layout(std430, binding = B_PROBE_TABLE) readonly buffer Table { ProbeEntry probes[]; };
layout(std430, binding = B_PROBE_RING) writeonly buffer Ring { real4 ring[]; };

real shepard_pressure(real4 v) { return v.x > 0.0 ? v.y / v.x : 0.0; }

real water_fraction(real4 v) {
  real open_space = 1.0 - v.w;
  return open_space > 0.25 ? clamp(v.x / open_space, 0.0, 1.0) : 0.0;
}

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  ProbeEntry e = probes[i];
  uint f = e.first_point;
  precise real4 out_value = real4(0.0);
  if (e.kind == PROBE_PRESSURE) {
    out_value.x = shepard_pressure(point_values[f]);
  } else if (e.kind == PROBE_VELOCITY) {
    real4 v = point_values[f];
    out_value.x = v.x > 0.0 ? v.z / v.x : 0.0;
  } else if (e.kind == PROBE_HEIGHT) {
    if (e.height == PROBE_HEIGHT_INTEGRATED) {
      for (uint k = 0u; k < e.point_count; ++k) out_value.x += water_fraction(point_values[f + k]) * probe_points[2u * (f + k) + 1u].w;
    } else {
      for (uint k = e.point_count; k > 0u; --k) {
        real phi = water_fraction(point_values[f + k - 1u]);
        if (phi < 0.5) continue;
        real above = k < e.point_count ? water_fraction(point_values[f + k]) : 0.0;
        real level = probe_points[2u * (f + k - 1u)].w, dz = probe_points[2u * (f + k - 1u) + 1u].w;
        out_value.x = level + dz * (phi - 0.5) / (phi - above);
        break;
      }
    }
  } else {
    for (uint k = 0u; k < e.point_count; ++k)
      out_value.xyz += shepard_pressure(point_values[f + k]) * probe_points[2u * (f + k) + 1u].xyz;
  }
  ring[pc.ring_slot * pc.n + i] = out_value;
}
