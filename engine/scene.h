// The model: a validated scene in SI units, fixed for a run (docs/DESIGN.md §3.3).
// io/scene.cpp fills it from TOML; the engine never sees TOML.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vksph {

using Vec3 = std::array<double, 3>;  // z (index 2) is 0 in 2D scenes

// A row of the solver registry (engine/solver.h); 0 is the default, WCSPH.
enum class SolverId : uint32_t {};
enum class Kernel { cubic_spline, wendland_c2, muller2003 };
enum class Precision { float32, float64 };
enum class GridSort { bitonic, counting, radix };
enum class NeighbourLists { automatic, on, off };  // simulation.neighbour_lists ("auto", "on", "off")
enum class TimeStepMode { adaptive, fixed };
enum class ViscosityModel { laminar, artificial, muller2003 };
enum class Eos { tait, linear };
enum class BoundaryMode { particles, reflect };
enum class ErrorNorm { max, mean };
enum class ProbeKind { pressure, velocity, height, force };
enum class HeightDefinition { threshold, integrated };
enum class Compression { zlib, lz4, none };
enum class Shifting { none, fickian, transport_velocity };
// The initial lattice of the fluid boxes and the walls (engine/particles.cpp)
enum class Lattice { automatic, square, hexagonal };
enum class DensityMode { summation, continuity };
enum class DensityDiffusion { none, molteni, fourtakas };
enum class SurfaceTensionModel { csf, becker2007 };

// Extra per-particle arrays a scene may request in output.fields (id, velocity, density and
// pressure are always written).
inline constexpr std::array<std::string_view, 4> kOutputFields = {"acceleration", "density_error",
                                                                  "neighbours", "active"};

struct FluidBox {
  Vec3 min{}, max{};
  Vec3 velocity{};                 // uniform initial velocity [m/s]
  bool taylor_green = false;       // velocity_field = "taylor_green"
  double velocity_amplitude = 0.0; // U [m/s] of the Taylor-Green field
};

struct FluidSphere {
  Vec3 center{};
  double radius = 0.0;
  Vec3 velocity{};
};

struct SolidSurface;

// [[fluid.mesh]]: the domain lattice inside a closed surface (3D).
struct FluidMesh {
  std::string file;
  double scale = 1.0;
  std::array<double, 4> rotate{0.0, 0.0, 1.0, 0.0};  // axis and angle [deg]
  Vec3 translate{};
  Vec3 velocity{};
  std::shared_ptr<const SolidSurface> surface;  // loaded and placed by io
};

struct ObstacleBox {
  Vec3 min{}, max{};
};

enum class BodyShape { box, sphere, mesh };
enum class Motion { fixed, oscillate, rotate, piston, flap, table };  // fixed: motion = "static"

// A closed surface loaded by the io layer (VTK's readers and implicit distance, io/body_mesh.cpp),
// placed in the scene: the engine asks it which side of the surface a point is on, and how far.
struct SolidSurface {
  virtual ~SolidSurface() = default;
  virtual double signed_distance(const Vec3& p) const = 0;  // [m], < 0 inside
  Vec3 lo{}, hi{};                                          // bounding box of the placed surface [m]
  uint64_t triangles = 0;
};

// One row of a table motion: time after start, displacement, angle about center/axis [rad].
struct MotionRow {
  double t = 0;
  Vec3 displacement{};
  double angle = 0;
};

// [[body]]: a solid made of boundary particles, static or with a prescribed motion (bodies.h).
struct Body {
  std::string name;
  BodyShape shape = BodyShape::box;
  Vec3 min{}, max{};                  // box
  Vec3 center{};                      // sphere centre; rotate, table: the centre of rotation
  double radius = 0.0;                // sphere
  std::string file;                   // mesh: the surface file; table (box, sphere): the CSV
  double scale = 1.0;                 // mesh placement: scale, then rotate, then translate
  std::array<double, 4> rotate{0.0, 0.0, 1.0, 0.0};  // axis and angle [deg]
  Vec3 translate{};
  int layers = 0;                     // 0: enough for the kernel (as the walls)
  Motion motion = Motion::fixed;
  double start = 0.0;                 // [s]
  Vec3 direction{1.0, 0.0, 0.0};      // oscillate, piston
  double amplitude = 0.0;             // oscillate [m]
  double period = 0.0;                // oscillate, piston, flap [s]
  double phase = 0.0;                 // oscillate [rad]
  double ramp = 0.0;                  // oscillate, piston, flap [periods]
  Vec3 axis{0.0, 0.0, 1.0};           // rotate, flap, table (3D)
  double angular_velocity = 0.0;      // rotate [rad/s]
  double wave_height = 0.0;           // piston, flap [m]
  double depth = 0.0;                 // piston, flap: still water depth h [m]
  Vec3 hinge{};                       // flap
  std::shared_ptr<const SolidSurface> surface;  // mesh: loaded and placed by io
  std::vector<MotionRow> table;                 // table: loaded by io
  bool moves() const { return motion != Motion::fixed; }
  // its particles turn: rotate, flap, or a table with a non-zero angle
  bool turns() const {
    if (motion == Motion::rotate || motion == Motion::flap) return true;
    if (motion == Motion::table)
      for (const auto& r : table)
        if (r.angle != 0) return true;
    return false;
  }
};

struct Probe {
  std::string name;
  ProbeKind kind = ProbeKind::pressure;
  Vec3 position{};
  double every = 0.0;  // [s] between samples; 0 = output.every
  HeightDefinition height = HeightDefinition::threshold;  // kind = height: which water level
};

struct Scene {
  std::string source = "<default>";  // the file it came from, for messages

  struct Simulation {
    int dimension = 3;
    SolverId solver{};
    Kernel kernel = Kernel::cubic_spline;
    Precision precision = Precision::float32;
    double end_time = 0.0;           // [s]
    Vec3 gravity{0.0, -9.81, 0.0};   // [m/s^2]
    uint64_t seed = 0;
    GridSort grid_sort = GridSort::radix;
    NeighbourLists neighbour_lists = NeighbourLists::automatic;
  } simulation;

  struct TimeStep {
    TimeStepMode mode = TimeStepMode::adaptive;
    double dt = 1e-3;   // fixed step, or the largest allowed in adaptive mode [s]
    double cfl = 0.4;
  } time_step;

  struct Fluid {
    double spacing = 0.0;       // [m]
    double support = 2.0;       // kernel support radius in units of spacing
    double rest_density = 1000.0;
    double viscosity = 0.0;     // kinematic [m^2/s]
    ViscosityModel viscosity_model = ViscosityModel::laminar;
    double artificial_alpha = 0.0;
    bool artificial_wall_friction = false;  // walls in the artificial viscosity (Akinci et al. 2012, eq. 11)
    double artificial_pressure = 0.0;       // eps of Monaghan 2000's repulsive core (issue #16 item 5); 0 = off
    double adhesion = 0.0;                  // beta of the walls' adhesion (Akinci, Akinci & Teschner 2013); 0 = off
    double surface_tension = 0.0;  // [N/m]
    SurfaceTensionModel surface_tension_model = SurfaceTensionModel::csf;  // engine/surface_tension.cpp
    Eos eos = Eos::tait;
    double speed_of_sound = 0.0;   // [m/s]; 0 = derived
    double jitter = 0.0;           // fraction of spacing
    bool hydrostatic_start = true; // compress the initial lattice to hydrostatic density
    Lattice lattice = Lattice::automatic;  // square, hexagonal, or auto (hexagonal_lattice_unsupported)
    // Particle shifting (engine/shifting.cpp): Lind et al. 2012 / Skillen et al. 2013
    Shifting shifting = Shifting::none;
    double shifting_coefficient = 2.0;       // A of D = A h |v_i| dt (Skillen et al. 2013)
    double shifting_max = 0.2;               // cap on |dr| [spacings]
    double shifting_surface_threshold = 0.75;// free surface where div r < this * dimension
    double background_pressure = 0.0;        // p_b of transport_velocity [Pa]; 0 = rho0 c^2 / gamma (Adami et al. 2013)
    // Density by summation, or evolved by the continuity equation with a diffusion term (engine/continuity.cpp)
    DensityMode density = DensityMode::summation;
    DensityDiffusion density_diffusion = DensityDiffusion::none;
    double density_diffusion_delta = 0.1;   // delta of the delta-SPH term (Molteni & Colagrossi 2009)
    std::vector<FluidBox> boxes;
    std::vector<FluidSphere> spheres;
    std::vector<FluidMesh> meshes;
  } fluid;

  struct Pcisph {
    double max_density_error = 0.01;
    ErrorNorm error = ErrorNorm::max;
    int min_iterations = 3;
    int max_iterations = 50;
    int max_failed_steps = 100;
    bool wall_constraint = true;  // wall particles solve a density constraint of their own
  } pcisph;

  struct Dfsph {
    double max_density_error = 0.0005;    // mean compression, fraction of rho0
    double max_divergence_error = 0.001;  // mean max(Drho/Dt, 0) dt, fraction of rho0
    int min_iterations = 2;
    int max_iterations = 100;
    bool divergence_solver = true;
    bool warm_start = true;
    bool wall_constraint = true;  // wall particles solve a density constraint of their own
    int max_failed_steps = 100;
  } dfsph;

  struct Guard {
    double max_density_error = 0.2;
    double max_lost_fraction = 0.01;
  } guard;

  std::vector<ObstacleBox> obstacles;
  std::vector<Body> bodies;

  struct Domain {
    Vec3 min{}, max{};
    BoundaryMode boundary = BoundaryMode::particles;
    double restitution = 0.5;
    std::array<bool, 3> periodic{false, false, false};
    std::vector<std::string> open;   // faces without walls: "-x", "+x", "-y", "+y", "-z", "+z"
    // bit 2a: the low face of axis a is open, bit 2a + 1: the high face
    uint32_t open_mask() const {
      uint32_t m = 0;
      for (const auto& f : open)
        if (f.size() == 2) m |= 1u << (2 * (f[1] - 'x') + (f[0] == '+' ? 1 : 0));
      return m;
    }
    bool is_open(int axis, bool high) const { return (open_mask() >> (2 * axis + (high ? 1 : 0))) & 1u; }
  } domain;

  struct Output {
    double every = 0.02;             // [s] between frames
    std::vector<std::string> fields; // extras from kOutputFields
    double checkpoint_every = 0.5;   // [s]
    Compression compression = Compression::zlib;
    bool boundary = false;           // write boundary.vtu once
  } output;

  std::vector<Probe> probes;

  std::string resolved_json;  // the resolved scene, every default filled in (for run.json)
  std::string hash;           // hex hash of resolved_json

  bool any_body_moves() const {
    for (const auto& b : bodies)
      if (b.moves()) return true;
    return false;
  }

  bool wants_field(std::string_view f) const {
    for (const auto& x : output.fields)
      if (x == f) return true;
    return false;
  }
};

// Why a scene cannot start from the hexagonal lattice (nullptr: it can). The lattice is fitted to the
// domain and continued into its walls, so it needs a 2D closed box of walls filled by fluid boxes only.
inline const char* hexagonal_lattice_unsupported(const Scene& s) {
  if (s.simulation.dimension != 2) return "it is 2D only";
  for (int a = 0; a < 2; ++a)
    if (s.domain.periodic[a]) return "a periodic axis is not supported";
  if (s.domain.open_mask() != 0) return "an open face is not supported";
  if (!s.obstacles.empty()) return "obstacles are not supported";
  if (!s.bodies.empty()) return "bodies are not supported";
  if (!s.fluid.spheres.empty() || !s.fluid.meshes.empty()) return "it fills fluid boxes only";
  for (const auto& b : s.fluid.boxes)
    if (b.taylor_green) return "a Taylor-Green box is not supported";
  return nullptr;
}

}  // namespace vksph
