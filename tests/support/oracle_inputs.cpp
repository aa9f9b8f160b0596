#include "tests/support/oracle_inputs.h"

#include <algorithm>
#include <random>

namespace vksph::test {

ParticleSet oracle_cloud(const Model& m, uint32_t n, bool one_cell, uint32_t seed, const CloudShape& shape) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ParticleSet ps;
  const double dx = m.spacing;
  const Vec3& lo = m.scene.domain.min;
  const uint32_t side = m.dimension == 2 ? shape.row : 7;
  const double cell_width = shape.cell_width.value_or(0.8 * dx);
  for (uint32_t k = 0; k < n; ++k) {
    Vec3 x{};
    if (one_cell) {
      for (int a = 0; a < m.dimension; ++a) x[a] = lo[a] + shape.cell_offset + cell_width * u(rng);
    } else {
      uint32_t i = k % side, j = (k / side) % side, l = k / (side * side);
      x = {lo[0] + (0.5 + i) * shape.pitch * dx, lo[1] + (0.5 + j) * shape.pitch * dx,
           m.dimension == 3 ? lo[2] + (0.5 + l) * shape.pitch * dx : 0.0};
      for (int a = 0; a < m.dimension; ++a) x[a] += shape.jitter * dx * (u(rng) - 0.5);
      if (shape.gap_at_periodic_face && m.scene.domain.periodic[0] && m.dimension == 2)
        x[0] = lo[0] + 0.95 * i * dx + (i == 0 ? 0.004 * dx * u(rng) : 0.3 * dx * (u(rng) - 0.5));
    }
    ps.position.push_back(x);
    const auto& s = shape.speed;
    const auto& c = shape.centre;
    ps.velocity.push_back({s[0] * (u(rng) - c[0]), s[1] * (u(rng) - c[1]), m.dimension == 3 ? s[2] * (u(rng) - c[2]) : 0.0});
  }
  return ps;
}

std::vector<double> read_reals(const gpu::Buffer& b, size_t n, bool fp64) {
  std::vector<double> out(n);
  if (fp64) {
    auto r = b.read<double>(n);
    std::copy(r.begin(), r.end(), out.begin());
  } else {
    auto r = b.read<float>(n);
    std::copy(r.begin(), r.end(), out.begin());
  }
  return out;
}

std::vector<Vec3> read_vec3s(const gpu::Buffer& b, size_t n, bool fp64) {
  auto r = read_reals(b, 4 * n, fp64);
  std::vector<Vec3> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = {r[4 * i], r[4 * i + 1], r[4 * i + 2]};
  return out;
}

}  // namespace vksph::test
