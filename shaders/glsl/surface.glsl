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
ivec3 hash_cell_of(vec3 x) { return ivec3(floor((x - S.origin.xyz) / S.hash_cell)); }
uint hash_key(ivec3 c) {
  return (uint(c.x) + S.hash_dim_x * (uint(c.y) + S.hash_dim_y * uint(c.z))) % S.hash_size;
}

// Cubic spline (Monaghan 1992) with support r: W(d) and dW/dd; W without branches as
// (2 - q)+^3 / 4 - (1 - q)+^3 (CPU devices run divergent branches both ways).
float spline_w(float d) {
  float q = 2.0 * d / S.support;
  float t2 = max(2.0 - q, 0.0), t1 = max(1.0 - q, 0.0);
  return S.kernel_norm * (0.25 * t2 * t2 * t2 - t1 * t1 * t1);
}
float spline_dw(float d) {
  float q = 2.0 * d / S.support;
  if (q < 1.0) return S.kernel_grad_norm * (-3.0 * q + 2.25 * q * q);
  if (q < 2.0) { float t = 2.0 - q; return S.kernel_grad_norm * (-0.75 * t * t); }
  return 0.0;
}

// Loop over the particles of the hashed cells overlapping the box [LO, HI]. With box keys
// (SURFACE_BOX_CELLS) the cells of a row along x are consecutive in the sorted order, so a row is
// one range of the counting sort's offsets (cell_offset); otherwise each cell is looked up and a
// particle counts only in its own cell, so colliding cells are never summed twice. Needs
// position_sorted, cell_start, cell_end and cell_offset; inside the body: j (sorted index).
#define SURFACE_BOX_LOOP_BEGIN(LO, HI)                                                           \
  {                                                                                              \
    ivec3 bl_lo = hash_cell_of(LO), bl_hi = hash_cell_of(HI);                                    \
    bool bl_box = (S.flags & SURFACE_BOX_CELLS) != 0u;                                           \
    if (bl_box) {                                                                                \
      bl_lo = max(bl_lo, ivec3(0));                                                              \
      bl_hi = min(bl_hi, ivec3(S.hash_dim_x, S.hash_dim_y, S.hash_dim_z) - 1);                   \
    }                                                                                            \
    for (int bl_z = bl_lo.z; bl_z <= bl_hi.z; ++bl_z)                                            \
      for (int bl_y = bl_lo.y; bl_y <= bl_hi.y; ++bl_y)                                          \
        for (int bl_x = bl_lo.x; bl_x <= bl_hi.x; ++bl_x) {                                      \
          ivec3 bl_n = ivec3(bl_x, bl_y, bl_z);                                                  \
          uint bl_key = hash_key(bl_n);                                                          \
          uint bl_s, bl_e;                                                                       \
          if (bl_box) {                                                                          \
            bl_s = cell_offset[bl_key];                                                          \
            bl_e = cell_offset[bl_key + uint(bl_hi.x - bl_x) + 1u];                              \
            bl_x = bl_hi.x;                                                                      \
          } else {                                                                               \
            bl_s = cell_start[bl_key];                                                           \
            if (bl_s == CELL_EMPTY) continue;                                                    \
            bl_e = cell_end[bl_key];                                                             \
          }                                                                                      \
          for (uint j = bl_s; j < bl_e; ++j) {                                                   \
            if (!bl_box && hash_cell_of(position_sorted[j].xyz) != bl_n) continue;
#define SURFACE_BOX_LOOP_END \
          }                  \
        }                    \
  }

// The bindings SURFACE_BOX_LOOP reads.
#define SURFACE_NEIGHBOUR_BUFFERS                                                                \
  layout(std430, binding = B_POSITION_SORTED) readonly buffer PosS { vec4 position_sorted[]; };  \
  layout(std430, binding = B_CELL_START) readonly buffer Start { uint cell_start[]; };           \
  layout(std430, binding = B_CELL_END) readonly buffer End { uint cell_end[]; };                 \
  layout(std430, binding = B_CELL_COUNT) readonly buffer Offsets { uint cell_offset[]; };
