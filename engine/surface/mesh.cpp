#include "engine/surface/mesh.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vksph::surface {
namespace {

struct DisjointSets {
  std::vector<uint32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

uint32_t triangle_components(const Mesh& m, std::vector<uint32_t>& component) {
  const size_t nt = m.triangle_count();
  DisjointSets sets(m.vertex_count());
  for (size_t t = 0; t < nt; ++t) {
    sets.join(m.triangles[3 * t], m.triangles[3 * t + 1]);
    sets.join(m.triangles[3 * t], m.triangles[3 * t + 2]);
  }
  std::vector<uint32_t> label(m.vertex_count(), UINT32_MAX);
  component.assign(nt, 0);
  uint32_t count = 0;
  for (size_t t = 0; t < nt; ++t) {
    uint32_t root = sets.find(m.triangles[3 * t]);
    if (label[root] == UINT32_MAX) label[root] = count++;
    component[t] = label[root];
  }
  return count;
}

MeshReport analyse(const Mesh& m) {
  MeshReport r;
  r.vertices = m.vertex_count();
  r.triangles = m.triangle_count();
  // directed edges (a, b) as keys min << 32 | max, with the direction in a separate bit
  std::vector<std::pair<uint64_t, int>> edges;
  edges.reserve(r.triangles * 3);
  std::vector<bool> used(r.vertices, false);
  auto P = [&](uint32_t v, int a) { return double(m.points[3 * size_t(v) + a]); };
  for (size_t t = 0; t < r.triangles; ++t) {
    uint32_t v[3] = {m.triangles[3 * t], m.triangles[3 * t + 1], m.triangles[3 * t + 2]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) ++r.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      used[v[k]] = true;
      uint32_t a = v[k], b = v[(k + 1) % 3];
      edges.emplace_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b), a < b ? 1 : -1);
    }
    double e1[3], e2[3], c[3];
    for (int a = 0; a < 3; ++a) {
      e1[a] = P(v[1], a) - P(v[0], a);
      e2[a] = P(v[2], a) - P(v[0], a);
    }
    c[0] = e1[1] * e2[2] - e1[2] * e2[1];
    c[1] = e1[2] * e2[0] - e1[0] * e2[2];
    c[2] = e1[0] * e2[1] - e1[1] * e2[0];
    r.area += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    // signed volume of the tetrahedron (0, v0, v1, v2)
    r.volume += (P(v[0], 0) * (P(v[1], 1) * P(v[2], 2) - P(v[1], 2) * P(v[2], 1)) -
                 P(v[0], 1) * (P(v[1], 0) * P(v[2], 2) - P(v[1], 2) * P(v[2], 0)) +
                 P(v[0], 2) * (P(v[1], 0) * P(v[2], 1) - P(v[1], 1) * P(v[2], 0))) / 6.0;
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    int dir = 0;
    while (j < edges.size() && edges[j].first == edges[i].first) dir += edges[j++].second;
    size_t count = j - i;
    ++r.edges;
    if (count == 1) ++r.boundary_edges;
    else if (count > 2) ++r.nonmanifold_edges;
    else if (dir != 0) ++r.misoriented_edges;
    i = j;
  }
  uint64_t referenced = 0;
  for (bool u : used) referenced += u;
  r.unreferenced_vertices = r.vertices - referenced;
  std::vector<uint32_t> comp;
  r.components = triangle_components(m, comp);
  r.euler = int64_t(referenced) - int64_t(r.edges) + int64_t(r.triangles);
  return r;
}

void remove_small_components(Mesh& m, uint64_t min_triangles) {
  if (min_triangles <= 1) return;
  std::vector<uint32_t> comp;
  uint32_t count = triangle_components(m, comp);
  std::vector<uint64_t> size(count, 0);
  for (uint32_t c : comp) ++size[c];
  std::vector<uint32_t> kept_tris;
  std::vector<uint32_t> remap(m.vertex_count(), UINT32_MAX);
  uint32_t next = 0;
  for (size_t t = 0; t < comp.size(); ++t) {
    if (size[comp[t]] < min_triangles) continue;
    for (int k = 0; k < 3; ++k) kept_tris.push_back(m.triangles[3 * t + k]);
  }
  // keep the vertices in their original order
  std::vector<bool> used(m.vertex_count(), false);
  for (uint32_t v : kept_tris) used[v] = true;
  Mesh out;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    if (!used[v]) continue;
    remap[v] = next++;
    for (int a = 0; a < 3; ++a) {
      out.points.push_back(m.points[3 * v + a]);
      if (!m.normals.empty()) out.normals.push_back(m.normals[3 * v + a]);
      if (!m.velocity.empty()) out.velocity.push_back(m.velocity[3 * v + a]);
    }
  }
  for (uint32_t& v : kept_tris) v = remap[v];
  out.triangles = std::move(kept_tris);
  m = std::move(out);
}

void recompute_normals(Mesh& m) {
  std::vector<double> n(m.points.size(), 0.0);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const uint32_t* v = &m.triangles[3 * t];
    double e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
      e1[a] = double(m.points[3 * v[1] + a]) - m.points[3 * v[0] + a];
      e2[a] = double(m.points[3 * v[2] + a]) - m.points[3 * v[0] + a];
    }
    double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) n[3 * v[k] + a] += c[a];
  }
  m.normals.resize(m.points.size());
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    double len = std::sqrt(n[3 * v] * n[3 * v] + n[3 * v + 1] * n[3 * v + 1] + n[3 * v + 2] * n[3 * v + 2]);
    for (int a = 0; a < 3; ++a) m.normals[3 * v + a] = len > 0 ? float(n[3 * v + a] / len) : 0.f;
  }
}

void taubin_smooth(Mesh& m, int iterations, double lambda, double mu) {
  if (iterations <= 0 || m.triangle_count() == 0) return;
  const size_t nv = m.vertex_count();
  // vertex neighbours from the triangle edges (each undirected edge once per side, deduplicated)
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.triangles[3 * t + k], b = m.triangles[3 * t + (k + 1) % 3];
      pairs.emplace_back(a, b);
      pairs.emplace_back(b, a);
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<uint32_t> start(nv + 1, 0);
  for (auto& p : pairs) ++start[p.first + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<double> x(m.points.begin(), m.points.end()), y(x.size());
  auto step = [&](double factor) {
    for (size_t v = 0; v < nv; ++v) {
      uint32_t b = start[v], e = start[v + 1];
      for (int a = 0; a < 3; ++a) {
        if (b == e) { y[3 * v + a] = x[3 * v + a]; continue; }
        double mean = 0;
        for (uint32_t k = b; k < e; ++k) mean += x[3 * size_t(pairs[k].second) + a];
        mean /= double(e - b);
        y[3 * v + a] = x[3 * v + a] + factor * (mean - x[3 * v + a]);
      }
    }
    std::swap(x, y);
  };
  for (int i = 0; i < iterations; ++i) {
    step(lambda);
    step(mu);
  }
  for (size_t i = 0; i < x.size(); ++i) m.points[i] = float(x[i]);
  recompute_normals(m);
}

}  // namespace vksph::surface
