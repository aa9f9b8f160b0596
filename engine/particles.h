// Initial particles of a scene: the fluid lattice (DESIGN.md §3.3) and the boundary particles
// of the walls and obstacles (Akinci et al. 2012), on the host, in double precision.
#pragma once

#include <vector>

#include "engine/model.h"

namespace vksph {

struct ParticleSet {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  size_t size() const { return position.size(); }
};

// Lattice x = min + (i + 1/2) dx in every box and sphere, minus obstacles, optional seeded jitter.
ParticleSet make_fluid(const Model& m);
// wall_layers layers outside every non-periodic domain face (corners included) and the
// lattice inside every obstacle; empty in reflect mode.
ParticleSet make_boundary(const Model& m);

}  // namespace vksph
