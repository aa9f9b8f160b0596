// Included by the surface passes (after common.glsl): the reconstruction's constants, the sparse
// brick grid of marching-cubes points, the spatial hash of the particles and the cubic spline.

layout(std430, binding = B_PARAMS) readonly buffer SurfaceParamsBlock { VKSPH_SURFACE_PARAMS_FIELDS(vec4) } S;

// Integer coordinates of a point of brick b, local index l (0..511).
ivec3 brick_local(uint l) { return ivec3(l & 7u, (l >> 3) & 7u, l >> 6); }
uint local_index(ivec3 l) { return uint(l.x) + 8u * (uint(l.y) + 8u * uint(l.z)); }

// Neighbour cells (edge = support) keyed by their linear index in the particles' box modulo the
// table size: a dense grid with coherent memory for compact fluid, a spatial hash (Teschner et al.
// 2003) with O(N) memory for a splash across a big box; colliding cells are told apart by the
// particle's own cell in the neighbour loop.
ivec3 hash_cell_of(vec3 x) { return ivec3(floor((x - S.origin.xyz) / S.support)); }
uint hash_key(ivec3 c) {
  return (uint(c.x) + S.hash_dim_x * (uint(c.y) + S.hash_dim_y * uint(c.z))) % S.hash_size;
}

// Cubic spline (Monaghan 1992) with support r: W(d) and dW/dd.
float spline_w(float d) {
  float q = 2.0 * d / S.support;
  if (q < 1.0) return S.kernel_norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  if (q < 2.0) { float t = 2.0 - q; return S.kernel_norm * 0.25 * t * t * t; }
  return 0.0;
}
float spline_dw(float d) {
  float q = 2.0 * d / S.support;
  if (q < 1.0) return S.kernel_grad_norm * (-3.0 * q + 2.25 * q * q);
  if (q < 2.0) { float t = 2.0 - q; return S.kernel_grad_norm * (-0.75 * t * t); }
  return 0.0;
}

// Loop over the particles within the support of X through the hashed cells (27 around X's cell);
// a particle counts only in its own cell, so colliding cells are never summed twice. Inside the
// body: j (sorted index), r = X - x_j, d2 = |r|^2.
#define SURFACE_NEIGHBOUR_LOOP_BEGIN(X, POSITIONS, CELL_START, CELL_END)                         \
  {                                                                                              \
    ivec3 sl_c = hash_cell_of(X);                                                                \
    float sl_r2 = S.support * S.support;                                                         \
    for (int sl_dz = -1; sl_dz <= 1; ++sl_dz)                                                    \
      for (int sl_dy = -1; sl_dy <= 1; ++sl_dy)                                                  \
        for (int sl_dx = -1; sl_dx <= 1; ++sl_dx) {                                              \
          ivec3 sl_n = sl_c + ivec3(sl_dx, sl_dy, sl_dz);                                        \
          uint sl_key = hash_key(sl_n);                                                          \
          uint sl_s = CELL_START[sl_key];                                                        \
          if (sl_s == CELL_EMPTY) continue;                                                      \
          uint sl_e = CELL_END[sl_key];                                                          \
          for (uint j = sl_s; j < sl_e; ++j) {                                                   \
            vec3 sl_x = POSITIONS[j].xyz;                                                        \
            vec3 r = X - sl_x;                                                                   \
            float d2 = dot(r, r);                                                                \
            if (d2 >= sl_r2) continue;                                                           \
            if (hash_cell_of(sl_x) != sl_n) continue;
#define SURFACE_NEIGHBOUR_LOOP_END \
          }                        \
        }                          \
  }
