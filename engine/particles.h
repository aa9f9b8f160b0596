// Initial particles of a scene: the fluid lattice (DESIGN.md §3.3) and the boundary particles
// of the walls and obstacles (Akinci et al. 2012), on the host, in double precision.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/model.h"

namespace vksph {

struct ParticleSet {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<uint32_t> body;  // boundary particles: 0 walls and obstacles, k for the scene's k-th body
  size_t size() const { return position.size(); }
};

// What the lattice makes of one fluid shape (vksph check and run report it, engine/model.cpp):
// its lattice points, those left out because they lie inside an obstacle, a box's filled extent.
struct ShapeFill {
  std::string name;                    // "fluid.box[0]", "fluid.sphere[1]"
  bool box = false;
  uint64_t lattice = 0;                // lattice points inside the shape, obstacles ignored
  std::vector<uint64_t> in_obstacle;   // per obstacle: points left out (a point counts for the first one)
  std::vector<uint64_t> in_body;       // per body: points left out (after the obstacles)
  Vec3 asked_extent{}, filled_extent{};  // box: max - min and n dx per axis (lattice from the min corner)
  uint64_t particles() const;
};
// Counts without building the particles: a box's lattice is a product, a sphere's and any shape's
// overlap with obstacles are enumerated (boxes only where they overlap an obstacle).
std::vector<ShapeFill> fluid_fill(const Model& m);

// A body's boundary particles: the domain lattice points x = dmin + (i + 1/2) dx inside its surface and
// less than `layers` spacings from it (the walls' rule, for any shape; Akinci et al. 2012).
int body_layers(const Model& m, const Body& b);
std::vector<Vec3> sample_body(const Model& m, const Body& b);
// The first body (scene order) holding p at rest, or -1.
int body_of(const Model& m, const Vec3& p);

// Lattice x = min + (i + 1/2) dx in every box and sphere, minus obstacles, optional seeded jitter.
ParticleSet make_fluid(const Model& m);
// wall_layers layers outside every domain face that is neither periodic nor open (corners included),
// the lattice inside every obstacle, then each body's particles (Model::body_particles); empty in
// reflect mode.
ParticleSet make_boundary(const Model& m);
// What fluid at rest puts around each wall particle (compute_wall_pressure), over the rest lattice
// x_l = min + (i + 1/2) dx of the whole domain (outside obstacles, periodic images included):
// phi = sum_l (m / rho0) W(x_b - x_l), the share of the kernel it fills, and
// head = rho0 g . (x_b - xbar), xbar = sum_l W x_l / sum_l W, the hydrostatic pressure from the
// centre of that fluid down to the wall particle [Pa].
// A wall particle with phi < kWallMinRestShare gets phi = head = 0 and no pressure of its own: where
// only the kernel's tail reaches the fluid, rho_b = sum / phi would turn round-off into pressure (a
// flat wall's first layer has phi 0.12-0.16 at support 2, its second 0.016-0.028 at support 3).
inline constexpr double kWallMinRestShare = 0.01;
// rho_h: the densest fluid at rest, EOS^-1(rho0 |g| H) at the foot of the highest column H, where
// compute_wall_pressure's hydrostatic range ends.
struct WallRestFluid {
  double phi = 0, head = 0, rho_h = 0;
  Vec3 offset{};  // rho0 (x_b - xbar_b) [kg/m^2]: head = g . offset (turning bodies turn it, compute_wall_pressure)
};
double hydrostatic_wall_density(const Model& m);  // rho_h [kg/m^3]
std::vector<WallRestFluid> boundary_rest_fluid(const Model& m, const std::vector<Vec3>& boundary);
// The sorted indices k of the wall particles within the support of the domain (boundary[order[k]]):
// the ones fluid can reach, for the solvers' wall constraints (pcisph/dfsph.wall_constraint). With
// moving bodies the boundary is re-sorted every step, so every boundary particle, 0..n-1.
std::vector<uint32_t> walls_within_reach(const Model& m, const std::vector<Vec3>& boundary,
                                         const std::vector<uint32_t>& order);

}  // namespace vksph
