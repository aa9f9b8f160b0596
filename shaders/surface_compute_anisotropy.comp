#version 450
// Surfaces, anisotropic step 2b (Yu & Turk 2013, sec. 3-4), per particle i: with the weight
// w_ij = 1 - (|x_i - x_j| / r_c)^3 (eq. 11), the weighted mean x_i^w, the smoothed centre
// (1 - lambda) x_i + lambda x_i^w (eq. 6) and the weighted covariance C_i about x_i^w (eq. 5);
// C = R diag(sigma) R^T by Jacobi rotations; axes below sigma_1 / k_r raised to it, scaled by k_s
// (eq. 15; k_n I for N_i <= N_eps neighbours), G_i = (1/h) R Sigma^-1 R^T (h = support / 2).
// Also the kernel's reach (support times its largest axis) and the largest reach + shift.
#include "shaders/glsl/common.glsl"
#include "shaders/glsl/surface.glsl"
#include "shaders/glsl/surface_anisotropic.glsl"

SURFACE_NEIGHBOUR_BUFFERS
layout(std430, binding = B_SURFACE_CENTRES) writeonly buffer Centres { vec4 centres[]; };
layout(std430, binding = B_SURFACE_ANISOTROPY) writeonly buffer Aniso { vec4 anisotropy[]; };
layout(std430, binding = B_SURFACE_REACH) buffer Reach { uint reach_bits; };

// One Jacobi rotation zeroing a[p][q] of the symmetric a; v collects the rotations (columns).
void jacobi_rotate(inout mat3 a, inout mat3 v, int p, int q) {
  float apq = a[q][p];
  if (apq == 0.0) return;
  float theta = (a[q][q] - a[p][p]) / (2.0 * apq);
  float t = sign(theta) / (abs(theta) + sqrt(theta * theta + 1.0));
  if (theta == 0.0) t = 1.0;
  float c = inversesqrt(t * t + 1.0), s = t * c;
  mat3 j = mat3(1.0);
  j[p][p] = c;
  j[q][q] = c;
  j[q][p] = s;
  j[p][q] = -s;
  a = transpose(j) * a * j;
  v = v * j;
}

void main() {
  uint i = global_index();
  if (i >= pc.n) return;
  vec3 xi = position_sorted[i].xyz;
  float rc = S.aniso_radius;
  float rc2 = rc * rc;
  // weighted sums of d = x_j - x_i in units of r_c (shifted: no cancellation at x_i)
  float sw = 0.0;
  vec3 sd = vec3(0.0);
  vec3 sdd = vec3(0.0), sdo = vec3(0.0);  // (xx, yy, zz), (xy, xz, yz)
  uint count = 0u;
  SURFACE_BOX_LOOP_BEGIN(xi - vec3(rc), xi + vec3(rc))
    vec3 d = position_sorted[j].xyz - xi;
    float d2 = dot(d, d);
    if (d2 >= rc2) continue;
    if (j != i) ++count;
    d /= rc;
    float q = sqrt(d2) / rc;
    float w = 1.0 - q * q * q;
    sw += w;
    sd += w * d;
    sdd += w * d * d;
    sdo += w * vec3(d.x * d.y, d.x * d.z, d.y * d.z);
  SURFACE_BOX_LOOP_END
  vec3 mean = sd / sw;
  vec3 cd = sdd / sw - mean * mean;
  vec3 co = sdo / sw - vec3(mean.x * mean.y, mean.x * mean.z, mean.y * mean.z);
  vec3 centre = xi + S.aniso_lambda * rc * mean;
  // Sigma (axes in units of the isotropic kernel) and its rotation R
  vec3 sigma = vec3(S.aniso_kn);
  mat3 rot = mat3(1.0);
  if (count > S.aniso_min_neighbours) {
    mat3 a = mat3(cd.x, co.x, co.y, co.x, cd.y, co.z, co.y, co.z, cd.z);
    for (int sweep = 0; sweep < 8; ++sweep) {
      jacobi_rotate(a, rot, 0, 1);
      jacobi_rotate(a, rot, 0, 2);
      jacobi_rotate(a, rot, 1, 2);
    }
    vec3 ev = max(vec3(a[0][0], a[1][1], a[2][2]), vec3(0.0));
    float s1 = max(ev.x, max(ev.y, ev.z));
    if (s1 > 1e-12) {
      sigma = S.aniso_ks * max(ev, vec3(s1 / S.aniso_kr));
      float top = max(sigma.x, max(sigma.y, sigma.z));
      if (top > S.aniso_max_axis) sigma *= S.aniso_max_axis / top;
    }
  }
  // G = (2 / support) R Sigma^-1 R^T
  float h_inv = 2.0 / S.support;
  mat3 g = rot * mat3(h_inv / sigma.x, 0.0, 0.0, 0.0, h_inv / sigma.y, 0.0, 0.0, 0.0, h_inv / sigma.z) * transpose(rot);
  float det = h_inv * h_inv * h_inv / (sigma.x * sigma.y * sigma.z);
  float reach = S.support * max(sigma.x, max(sigma.y, sigma.z));
  centres[i] = vec4(centre, reach);
  anisotropy[2u * i] = vec4(g[0][0], g[1][1], g[2][2], det);
  anisotropy[2u * i + 1u] = vec4(g[1][0], g[2][0], g[2][1], 0.0);
  atomicMax(reach_bits, floatBitsToUint(reach + distance(centre, xi)));
}
