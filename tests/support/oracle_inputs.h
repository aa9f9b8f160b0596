// Test support: the random particle clouds the GPU pass oracles run on, and their readbacks.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/model.h"
#include "engine/particles.h"

namespace vksph::test {

// How a cloud is laid out. A lattice from the domain's low corner: particle k at lattice point
// (k % row, k / row % row, k / row^2) (z = 0 in 2D; 3D rows of 7), pitch spacings apart, each
// coordinate moved by jitter * spacing * (u - 1/2); or, with one_cell, every coordinate
// lo + cell_offset + cell_width * u (inside the first grid cell). Velocity component a is
// speed[a] * (u - centre[a]). u is uniform on [0, 1) from std::mt19937(seed), drawn in that order.
struct CloudShape {
  uint32_t row = 20;                  // 2D: particles per lattice row
  double pitch = 1.0;                 // lattice pitch [spacings] (below 1: compressed)
  double jitter = 0.2;                // [spacings]
  double cell_offset = 0.2;           // one_cell: [m] above the domain's low corner
  std::optional<double> cell_width;   // one_cell: [m]; 0.8 spacings when not given
  Vec3 speed{0.4, 0.4, 0.4};          // [m/s]
  Vec3 centre{0.5, 0.5, 0.5};
  // Periodic x (2D): columns 0.95 spacings apart from just inside the lower face (the first column
  // 0.004 spacings into it at most), so the first column's gap behind the face is wider than inside.
  bool gap_at_periodic_face = false;
};

// n particles for the model's domain, the same for the same seed.
ParticleSet oracle_cloud(const Model& m, uint32_t n, bool one_cell, uint32_t seed, const CloudShape& shape = {});

// A buffer of reals (float32 or float64 by the run's precision) as doubles; real4 arrays as Vec3.
std::vector<double> read_reals(const gpu::Buffer& b, size_t n, bool fp64);
std::vector<Vec3> read_vec3s(const gpu::Buffer& b, size_t n, bool fp64);

}  // namespace vksph::test
