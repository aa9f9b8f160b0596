// Included by the anisotropic surface passes (after surface.glsl): Yu & Turk 2013 kernels
// W(d, G) = det(G) P(|G d|), P the cubic spline of unit smoothing length (support 2), and a loop
// over the particles whose hashed cells lie within a radius of a point.

// Cubic spline with h = 1 (Monaghan 1992): P(q) and dP/dq; a G of (2 / support) I gives the
// isotropic kernel of spline_w.
float unit_spline(float q) {
  if (q < 1.0) return (1.0 - 1.5 * q * q + 0.75 * q * q * q) / 3.14159265358979;
  if (q < 2.0) { float t = 2.0 - q; return 0.25 * t * t * t / 3.14159265358979; }
  return 0.0;
}
float unit_spline_dq(float q) {
  if (q < 1.0) return (-3.0 * q + 2.25 * q * q) / 3.14159265358979;
  if (q < 2.0) { float t = 2.0 - q; return -0.75 * t * t / 3.14159265358979; }
  return 0.0;
}

// G d for the symmetric G stored as (xx, yy, zz, det), (xy, xz, yz, 0).
vec3 apply_g(vec4 g0, vec4 g1, vec3 d) {
  return vec3(g0.x * d.x + g1.x * d.y + g1.y * d.z, g1.x * d.x + g0.y * d.y + g1.z * d.z,
              g1.y * d.x + g1.z * d.y + g0.z * d.z);
}

// Loop over the particles in the hashed cells within R of X (each counted in its own cell only).
// Inside the body: j (sorted index).
#define SURFACE_RADIUS_LOOP_BEGIN(X, R, POSITIONS, CELL_START, CELL_END)                         \
  {                                                                                              \
    ivec3 rl_lo = hash_cell_of((X) - vec3(R));                                                   \
    ivec3 rl_hi = hash_cell_of((X) + vec3(R));                                                   \
    for (int rl_z = rl_lo.z; rl_z <= rl_hi.z; ++rl_z)                                            \
      for (int rl_y = rl_lo.y; rl_y <= rl_hi.y; ++rl_y)                                          \
        for (int rl_x = rl_lo.x; rl_x <= rl_hi.x; ++rl_x) {                                      \
          ivec3 rl_n = ivec3(rl_x, rl_y, rl_z);                                                  \
          uint rl_key = hash_key(rl_n);                                                          \
          uint rl_s = CELL_START[rl_key];                                                        \
          if (rl_s == CELL_EMPTY) continue;                                                      \
          uint rl_e = CELL_END[rl_key];                                                          \
          for (uint j = rl_s; j < rl_e; ++j) {                                                   \
            if (hash_cell_of(POSITIONS[j].xyz) != rl_n) continue;
#define SURFACE_RADIUS_LOOP_END \
          }                     \
        }                       \
  }
