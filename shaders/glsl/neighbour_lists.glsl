// The fluid particle's neighbour loop (issue #20 item 2), for passes that run between the grid's
// build and the next move of the positions. With SPEC_NEIGHBOUR_LISTS = 1 it reads the step's lists
// (build_neighbour_lists: the grid's own traversal recorded once, so the same j in the same order and
// the same sums, bit for bit); without them, or for a particle whose neighbours overflowed its
// P.neighbour_capacity slots, it walks the grid as NEIGHBOUR_LOOP_BEGIN does. Included after
// particles.glsl. SET: 0 the fluid (POSITIONS = position), 1 the boundary (boundary_position).
// LISTED_NEIGHBOUR_LOOP_BEGIN names the list and its counts (DFSPH's walls have their own).
layout(constant_id = SPEC_NEIGHBOUR_LISTS) const uint NEIGHBOUR_LISTS = 0u;
layout(std430, binding = B_STEP_NEIGHBOURS) readonly buffer StepNeighbours { uint step_neighbours[]; };
layout(std430, binding = B_STEP_NEIGHBOUR_COUNT) readonly buffer StepNeighbourCount { uvec2 step_neighbour_count[]; };

#define LISTED_NEIGHBOUR_LOOP_BEGIN(LIST, COUNT, I, SET, XI, POSITIONS, CELL_START, CELL_END)    \
  {                                                                                              \
    bool nl_listed = false;                                                                      \
    uint nl_first = 0u, nl_count = 0u;                                                           \
    if (NEIGHBOUR_LISTS == 1u) {                                                                 \
      uvec2 nl_n = COUNT[I];                                                                     \
      nl_listed = nl_n.x + nl_n.y <= P.neighbour_capacity;                                       \
      nl_first = (I) * P.neighbour_capacity + ((SET) == 0u ? 0u : nl_n.x);                       \
      nl_count = (SET) == 0u ? nl_n.x : nl_n.y;                                                  \
    }                                                                                            \
    ivec3 nl_c = cell_of(XI);                                                                    \
    int nl_nxy = nl_listed ? 0 : 1;                                                              \
    int nl_nz = DIMENSION == 3u ? nl_nxy : 0;                                                    \
    real nl_h2 = P.support * P.support;                                                          \
    for (int nl_dz = -nl_nz; nl_dz <= nl_nz; ++nl_dz)                                            \
      for (int nl_dy = -nl_nxy; nl_dy <= nl_nxy; ++nl_dy)                                        \
        for (int nl_dx = -nl_nxy; nl_dx <= nl_nxy; ++nl_dx) {                                    \
          uint nl_s = nl_first, nl_e = nl_first + nl_count;                                      \
          if (!nl_listed) {                                                                      \
            uint nl_key;                                                                         \
            if (!cell_key(nl_c + ivec3(nl_dx, nl_dy, nl_dz), nl_key)) continue;                  \
            nl_s = CELL_START[nl_key];                                                           \
            if (nl_s == CELL_EMPTY) continue;                                                    \
            nl_e = CELL_END[nl_key];                                                             \
          }                                                                                      \
          for (uint nl_k = nl_s; nl_k < nl_e; ++nl_k) {                                          \
            uint j = nl_listed ? LIST[nl_k] : nl_k;                                              \
            real3 r = min_image(XI - POSITIONS[j].xyz);                                          \
            real r2 = dot(r, r);                                                                 \
            if (r2 >= nl_h2) continue;
#define LISTED_NEIGHBOUR_LOOP_END \
          }                         \
        }                           \
  }

// A fluid particle's loops read the step's lists (build_neighbour_lists).
#define PARTICLE_NEIGHBOUR_LOOP_BEGIN(I, SET, XI, POSITIONS, CELL_START, CELL_END) \
  LISTED_NEIGHBOUR_LOOP_BEGIN(step_neighbours, step_neighbour_count, I, SET, XI, POSITIONS, CELL_START, CELL_END)
#define PARTICLE_NEIGHBOUR_LOOP_END LISTED_NEIGHBOUR_LOOP_END
