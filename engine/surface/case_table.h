// The marching-cubes case table (Lorensen & Cline 1987), derived here rather than copied: for each
// of the 256 inside/outside corner patterns the iso-lines on the six faces are joined into loops
// and each loop is fanned into triangles. Ambiguous faces (two diagonal inside corners) always
// separate the inside corners, a rule that depends only on the face, so the two cells sharing a
// face draw the same segments there: the surface is watertight (the original table, which uses
// complementary symmetry, is not).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace vksph::surface {

// Corner k of a cell is at offset (k & 1, k >> 1 & 1, k >> 2 & 1); bit k of a case is set when
// corner k is inside (f > iso). Edge e runs along axis a = e >> 2 from the corner with offset 0
// on a, (e & 1) on axis (a + 1) % 3 and (e >> 1 & 1) on axis (a + 2) % 3.
std::array<int, 3> edge_origin(int edge);
int edge_axis(int edge);

struct CaseTable {
  // 16 uints per case (gpu::SURFACE_TABLE_STRIDE): triangles with edges packed 4 bits each
  // (e0 | e1 << 4 | e2 << 8), counter-clockwise seen from outside (f < iso), then the count.
  std::vector<uint32_t> packed;
  // Per case: triangles as edge triples (the same, unpacked).
  std::array<std::vector<std::array<int, 3>>, 256> triangles;
};

// Built once; throws std::logic_error if a case cannot be closed into loops (a bug).
const CaseTable& case_table();

}  // namespace vksph::surface
