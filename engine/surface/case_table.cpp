#include "engine/surface/case_table.h"

#include <stdexcept>
#include <string>

#include "shaders/shared/contract.h"

namespace vksph::surface {
namespace {

using Vec = std::array<double, 3>;

Vec sub(Vec a, Vec b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(Vec a, Vec b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(Vec a, Vec b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec corner_pos(int k) { return {double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)}; }
int corner_of(std::array<int, 3> o) { return o[0] | (o[1] << 1) | (o[2] << 2); }

// The two corners an edge joins.
std::array<int, 2> edge_corners(int e) {
  auto o = edge_origin(e);
  int lo = corner_of(o);
  o[edge_axis(e)] = 1;
  return {lo, corner_of(o)};
}
Vec edge_mid(int e) {
  auto c = edge_corners(e);
  Vec a = corner_pos(c[0]), b = corner_pos(c[1]);
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}
// Faces are (axis, side); an edge lies on the two faces of its other axes at its offsets there.
bool on_face(int e, int axis, int side) { return edge_axis(e) != axis && edge_origin(e)[axis] == side; }
bool share_face(int e0, int e1) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      if (on_face(e0, axis, side) && on_face(e1, axis, side)) return true;
  return false;
}

std::vector<std::array<int, 3>> triangulate(int cube) {
  auto inside = [cube](int k) { return ((cube >> k) & 1) != 0; };
  auto crossed = [&](int e) { auto c = edge_corners(e); return inside(c[0]) != inside(c[1]); };
  int next[12];
  for (int& n : next) n = -1;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      std::vector<int> corners, edges;
      for (int k = 0; k < 8; ++k)
        if (((k >> axis) & 1) == side) corners.push_back(k);
      for (int e = 0; e < 12; ++e)
        if (on_face(e, axis, side) && crossed(e)) edges.push_back(e);
      if (edges.empty()) continue;
      Vec face_normal{0, 0, 0};
      face_normal[axis] = side ? 1.0 : -1.0;
      Vec centre{0.5, 0.5, 0.5};
      centre[axis] = side;
      // Segments (e0, e1) and, for each, a vector m across it from the inside to the outside.
      std::vector<std::array<int, 2>> segments;
      std::vector<Vec> across;
      if (edges.size() == 2) {
        Vec in{0, 0, 0}, out{0, 0, 0};
        int nin = 0, nout = 0;
        for (int k : corners) {
          Vec p = corner_pos(k);
          Vec& acc = inside(k) ? in : out;
          (inside(k) ? nin : nout)++;
          for (int i = 0; i < 3; ++i) acc[i] += p[i];
        }
        for (int i = 0; i < 3; ++i) { in[i] /= nin; out[i] /= nout; }
        segments.push_back({edges[0], edges[1]});
        across.push_back(sub(out, in));
      } else {
        // ambiguous face: one segment cuts off each inside corner
        for (int k : corners) {
          if (!inside(k)) continue;
          std::vector<int> touching;
          for (int e : edges) {
            auto c = edge_corners(e);
            if (c[0] == k || c[1] == k) touching.push_back(e);
          }
          if (touching.size() != 2) throw std::logic_error("case table: bad ambiguous face");
          segments.push_back({touching[0], touching[1]});
          across.push_back(sub(centre, corner_pos(k)));
        }
      }
      // Direct each segment so the surface, whose part in this cell lies behind the face, is
      // counter-clockwise seen from the outside side: (m x t) . n_face < 0.
      for (size_t s = 0; s < segments.size(); ++s) {
        auto [a, b] = segments[s];
        Vec t = sub(edge_mid(b), edge_mid(a));
        if (dot(cross(across[s], t), face_normal) > 0) std::swap(a, b);
        if (next[a] != -1) throw std::logic_error("case table: edge with two successors");
        next[a] = b;
      }
    }
  std::vector<std::array<int, 3>> tris;
  bool used[12] = {};
  for (int start = 0; start < 12; ++start) {
    if (!crossed(start) || used[start]) continue;
    std::vector<int> loop;
    for (int e = start; !used[e]; e = next[e]) {
      if (e < 0 || next[e] < 0) throw std::logic_error("case table: open loop in case " + std::to_string(cube));
      used[e] = true;
      loop.push_back(e);
    }
    if (loop.size() < 3) throw std::logic_error("case table: loop shorter than 3 in case " + std::to_string(cube));
    // Fan from the apex whose diagonals least often join two edges of one face (such a diagonal
    // could meet the neighbour cell's).
    const size_t L = loop.size();
    size_t best = 0, best_bad = ~size_t(0);
    for (size_t apex = 0; apex < L; ++apex) {
      size_t bad = 0;
      for (size_t k = 2; k + 1 < L; ++k) bad += share_face(loop[apex], loop[(apex + k) % L]);
      if (bad < best_bad) { best_bad = bad; best = apex; }
    }
    for (size_t k = 1; k + 1 < L; ++k)
      tris.push_back({loop[best], loop[(best + k) % L], loop[(best + k + 1) % L]});
  }
  return tris;
}

CaseTable build() {
  CaseTable t;
  t.packed.assign(256 * gpu::SURFACE_TABLE_STRIDE, 0);
  for (int cube = 0; cube < 256; ++cube) {
    t.triangles[cube] = triangulate(cube);
    const auto& tris = t.triangles[cube];
    if (tris.size() > gpu::SURFACE_TABLE_STRIDE - 1) throw std::logic_error("case table: too many triangles");
    for (size_t i = 0; i < tris.size(); ++i)
      t.packed[cube * gpu::SURFACE_TABLE_STRIDE + i] = tris[i][0] | (tris[i][1] << 4) | (tris[i][2] << 8);
    t.packed[cube * gpu::SURFACE_TABLE_STRIDE + gpu::SURFACE_TABLE_STRIDE - 1] = uint32_t(tris.size());
  }
  return t;
}

}  // namespace

std::array<int, 3> edge_origin(int e) {
  int a = e >> 2;
  std::array<int, 3> o{0, 0, 0};
  o[(a + 1) % 3] = e & 1;
  o[(a + 2) % 3] = (e >> 1) & 1;
  return o;
}
int edge_axis(int e) { return e >> 2; }

const CaseTable& case_table() {
  static const CaseTable table = build();
  return table;
}

}  // namespace vksph::surface
