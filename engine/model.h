// Everything derived from a validated scene before any buffer exists: kernel constants, the
// calibrated mass, the speed of sound, the neighbour grid, which passes the scene needs.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/kernels.h"
#include "engine/scene.h"

namespace vksph {

// A scene that is valid TOML but cannot be run (e.g. a periodic axis shorter than 3 cells):
// bad input, exit status 2 at the CLI. The message starts with the scene file.
struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Model {
  Scene scene;
  int dimension = 3;
  double spacing = 0.0;        // dx [m]
  double support = 0.0;        // H [m]
  double smoothing_length = 0; // h = H / 2
  KernelConstants kernel;
  // The hexagonal lattice (fluid.lattice; 2D): columns hex_b apart along x, points hex_a apart along y
  // in a column, odd columns raised by hex_a / 2, fitted to the domain (hex_columns x hex_rows points):
  // x = xmin + (c + 1/2) hex_b, y = ymin + (k + 1/4 + (c odd) / 2) hex_a; the walls continue it.
  bool hexagonal = false;
  double hex_a = 0.0, hex_b = 0.0;
  int hex_columns = 0, hex_rows = 0;
  double lattice_sum = 0.0;    // sum_j W dx^d on the initial lattice (1 for an exact kernel)
  double mass = 0.0;           // rho0 / sum_j W: the lattice starts at exactly rest density
  double boundary_volume = 0.0;// Akinci 2012 V_b on the lattice = mass / rho0
  double speed_of_sound = 0.0;
  std::string speed_of_sound_source;  // "scene" or how it was derived
  double eos_stiffness = 0.0;  // Tait B = rho0 c^2 / 7, linear k = c^2
  double fluid_height = 0.0;   // extent of the fluid along gravity [m]
  int wall_layers = 0;         // boundary-particle layers outside each wall
  Vec3 grid_min{};
  Vec3 cell_size{};
  std::array<uint32_t, 3> grid_dims{1, 1, 1};
  uint32_t cell_count = 1;
  uint32_t periodic_mask = 0;
  bool viscosity_pass = false;
  bool clamp_pressure = true;  // p = max(p, 0) unless the domain is periodic on every axis
  bool boundary_particles = true;
  std::vector<std::vector<Vec3>> body_particles;  // per scene body: its boundary particles at rest
  bool bodies_move = false;    // a [[body]] has a motion: its particles are moved and re-sorted every step
  bool bodies_turn = false;    // a moving [[body]] turns (Body::turns): WCSPH turns its wall particles' head_b with it
  // simulation.neighbour_lists: the step's neighbour lists, with this many slots per fluid particle
  bool neighbour_lists = false;
  uint32_t neighbour_capacity = 0;
  std::vector<std::string> warnings;  // printed by vksph run and check (e.g. float32 far from the origin)
};

Model make_model(const Scene& scene);
// The offsets from one point of the initial lattice (square, or Model::hexagonal) to every lattice
// point closer than the support, itself included: the prototype neighbourhood of the mass, V_b,
// PCISPH's delta and DFSPH's alpha cap.
std::vector<Vec3> lattice_offsets(const Model& m);

const char* name_of(Kernel k);
const char* name_of(ViscosityModel v);

}  // namespace vksph
