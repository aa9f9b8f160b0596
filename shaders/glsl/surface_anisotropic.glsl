// Included by the anisotropic surface passes (after surface.glsl): Yu & Turk 2013 kernels
// W(d, G) = det(G) P(|G d|), P the cubic spline of unit smoothing length (support 2), and a loop
// over the particles whose hashed cells lie within a radius of a point.

// Cubic spline with h = 1 (Monaghan 1992): P(q) and dP/dq; a G of (2 / support) I gives the
// isotropic kernel of spline_w.
float unit_spline(float q) {
  float t2 = max(2.0 - q, 0.0), t1 = max(1.0 - q, 0.0);
  return (0.25 * t2 * t2 * t2 - t1 * t1 * t1) / 3.14159265358979;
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

