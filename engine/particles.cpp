#include "engine/particles.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

namespace vksph {
namespace {

// Number of lattice points of spacing dx that fit in a length (tolerant to round-off).
long lattice_count(double len, double dx) { return static_cast<long>(std::floor(len / dx + 1e-6)); }

bool inside_box(const Vec3& p, const Vec3& lo, const Vec3& hi, int d) {
  for (int a = 0; a < d; ++a)
    if (p[a] < lo[a] || p[a] > hi[a]) return false;
  return true;
}

bool in_obstacle(const Model& m, const Vec3& p) {
  for (const auto& o : m.scene.obstacles)
    if (inside_box(p, o.min, o.max, m.dimension)) return true;
  return false;
}

// Every lattice point x = lo + (i + 1/2) dx inside [lo, hi].
template <class F> void for_lattice(const Vec3& lo, const Vec3& hi, int d, double dx, F&& f) {
  long n[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) n[a] = lattice_count(hi[a] - lo[a], dx);
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) {
        Vec3 p{lo[0] + (i + 0.5) * dx, lo[1] + (j + 0.5) * dx, d == 3 ? lo[2] + (k + 0.5) * dx : 0.0};
        f(p);
      }
}


// Hydrostatic start: density at depth d is the EOS inverse of p = rho0 |g| d (Tait:
// rho/rho0 = (1 + p/B)^(1/7), Becker & Teschner 2007 eq. 6; linear: 1 + p/k), and each vertical
// lattice gap of a column shrinks by rho0/rho, so the column starts at rest instead of dropping
// and ringing (its lowest acoustic mode damps over tens of seconds). Only for gravity along one axis.
void compress_hydrostatically(const Model& m, ParticleSet& ps) {
  const Vec3& g = m.scene.simulation.gravity;
  int axis = -1, nonzero = 0;
  for (int a = 0; a < m.dimension; ++a)
    if (g[a] != 0.0) axis = a, ++nonzero;
  if (nonzero != 1 || ps.size() == 0) return;
  const double up = g[axis] < 0 ? 1.0 : -1.0, gabs = std::abs(g[axis]), dx = m.spacing;
  const double rho0 = m.scene.fluid.rest_density;
  auto compression = [&](double depth) {  // rho0 / rho at this depth
    double p = rho0 * gabs * std::max(depth, 0.0);
    double ratio = m.scene.fluid.eos == Eos::tait ? std::pow(1.0 + p / m.eos_stiffness, 1.0 / 7.0)
                                                  : 1.0 + p / (rho0 * m.eos_stiffness);
    return 1.0 / ratio;
  };
  // Columns: particles with the same transverse lattice coordinates.
  std::map<std::array<long long, 2>, std::vector<size_t>> columns;
  for (size_t i = 0; i < ps.size(); ++i) {
    std::array<long long, 2> key{0, 0};
    int k = 0;
    for (int a = 0; a < m.dimension; ++a)
      if (a != axis) key[k++] = std::llround(ps.position[i][a] / dx * 4.0);
    columns[key].push_back(i);
  }
  for (auto& [key, idx] : columns) {
    auto height = [&](size_t i) { return up * ps.position[i][axis]; };
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return height(a) < height(b); });
    const double top = height(idx.back()) + 0.5 * dx;
    double prev_old = height(idx[0]), prev_new = prev_old;
    for (size_t k = 1; k < idx.size(); ++k) {
      double h = height(idx[k]), gap = h - prev_old;
      // a gap wider than the lattice (an obstacle in the column) keeps its width
      double scaled = gap < 1.5 * dx ? gap * compression(top - 0.5 * (h + prev_old)) : gap;
      prev_old = h;
      prev_new += scaled;
      ps.position[idx[k]][axis] = up * prev_new;
    }
  }
}

}  // namespace

ParticleSet make_fluid(const Model& m) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  ParticleSet out;
  for (const auto& b : s.fluid.boxes) {
    double L = b.max[0] - b.min[0];
    for_lattice(b.min, b.max, d, dx, [&](const Vec3& p) {
      if (in_obstacle(m, p)) return;
      Vec3 v = b.velocity;
      if (b.taylor_green) {
        // u = -U cos(2 pi x / L) sin(2 pi y / L), v = U sin(2 pi x / L) cos(2 pi y / L)
        const double k = 2.0 * std::numbers::pi / L;
        double x = p[0] - b.min[0], y = p[1] - b.min[1];
        v = {-b.velocity_amplitude * std::cos(k * x) * std::sin(k * y),
             b.velocity_amplitude * std::sin(k * x) * std::cos(k * y), 0.0};
      }
      out.position.push_back(p);
      out.velocity.push_back(v);
    });
  }
  for (const auto& sp : s.fluid.spheres) {
    for_lattice(s.domain.min, s.domain.max, d, dx, [&](const Vec3& p) {
      double r2 = 0;
      for (int a = 0; a < d; ++a) r2 += (p[a] - sp.center[a]) * (p[a] - sp.center[a]);
      if (r2 >= sp.radius * sp.radius || in_obstacle(m, p)) return;
      out.position.push_back(p);
      out.velocity.push_back(sp.velocity);
    });
  }
  // (PCISPH holds density at rho0: its fluid starts uncompressed)
  if (s.fluid.hydrostatic_start && s.simulation.solver == Solver::wcsph) compress_hydrostatically(m, out);
  if (s.fluid.jitter > 0) {
    std::mt19937_64 rng(s.simulation.seed);
    std::uniform_real_distribution<double> u(-s.fluid.jitter * dx, s.fluid.jitter * dx);
    for (auto& p : out.position)
      for (int a = 0; a < d; ++a) p[a] += u(rng);
  }
  return out;
}

ParticleSet make_boundary(const Model& m) {
  ParticleSet out;
  if (!m.boundary_particles) return out;
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  // Per axis: wall layers below, the interior lattice, wall layers above (periodic: interior only).
  std::vector<double> coords[3];
  std::vector<bool> outside[3];
  for (int a = 0; a < 3; ++a) {
    if (a >= d) {
      coords[a] = {0.0};
      outside[a] = {false};
      continue;
    }
    double lo = s.domain.min[a], hi = s.domain.max[a];
    bool walls = !s.domain.periodic[a];
    if (walls)
      for (int i = m.wall_layers - 1; i >= 0; --i) coords[a].push_back(lo - (i + 0.5) * dx), outside[a].push_back(true);
    long n = walls ? static_cast<long>(std::ceil((hi - lo) / dx - 1e-6)) : lattice_count(hi - lo, dx);
    for (long k = 0; k < n; ++k) {
      double x = lo + (k + 0.5) * dx;
      if (x > hi) break;
      coords[a].push_back(x);
      outside[a].push_back(false);
    }
    if (walls)
      for (int i = 0; i < m.wall_layers; ++i) coords[a].push_back(hi + (i + 0.5) * dx), outside[a].push_back(true);
  }
  for (size_t k = 0; k < coords[2].size(); ++k)
    for (size_t j = 0; j < coords[1].size(); ++j)
      for (size_t i = 0; i < coords[0].size(); ++i) {
        if (!(outside[0][i] || outside[1][j] || outside[2][k])) continue;
        out.position.push_back({coords[0][i], coords[1][j], coords[2][k]});
      }
  for (const auto& o : s.obstacles)
    for_lattice(s.domain.min, s.domain.max, d, dx, [&](const Vec3& p) {
      if (inside_box(p, o.min, o.max, d)) out.position.push_back(p);
    });
  out.velocity.assign(out.position.size(), Vec3{0, 0, 0});
  return out;
}

}  // namespace vksph
