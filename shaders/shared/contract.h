// The host/GPU contract: included by every .comp file and by the C++ engine.
// Bindings, push constants, specialization-constant ids, sentinels and the shared structs.
// std430 layouts: vec4-sized members first, then scalars; tests/test_contract.cpp checks them.
#ifndef VKSPH_CONTRACT_H
#define VKSPH_CONTRACT_H

#ifdef __cplusplus
#include <cstdint>
namespace vksph::gpu {
using uint = std::uint32_t;
struct alignas(16) Float4 { float x, y, z, w; };
struct alignas(32) Double4 { double x, y, z, w; };
#define VKSPH_CONST inline constexpr uint
#else
#define VKSPH_CONST const uint
#endif

// Specialization constant ids (layout(constant_id = ...)).
VKSPH_CONST SPEC_WORKGROUP_SIZE = 0;  // local_size_x
VKSPH_CONST SPEC_DIMENSION = 1;       // 2 | 3
VKSPH_CONST SPEC_KERNEL = 2;          // KERNEL_*
VKSPH_CONST SPEC_EOS = 3;             // EOS_*
VKSPH_CONST SPEC_VISCOSITY = 4;       // VISCOSITY_*
VKSPH_CONST SPEC_BOUNDARY = 5;        // BOUNDARY_*
VKSPH_CONST SPEC_PERIODIC = 6;        // bit a set: axis a is periodic
VKSPH_CONST SPEC_CLAMP_PRESSURE = 7;  // 1: p = max(p, 0) (free surfaces), 0: keep negative pressure
VKSPH_CONST SPEC_SURFACE_TENSION = 8; // SURFACE_TENSION_*: none, cohesion (Becker & Teschner 2007) or CSF
// How the shared passes behave under the run's solver (engine/solver.h, SolverTraits):
VKSPH_CONST SPEC_EOS_PRESSURE = 9;    // 1: compute_density writes p = EOS(rho) every step; 0: the solver owns p
VKSPH_CONST SPEC_PRESSURE_FORCE = 10; // 1: compute_forces adds the pressure force; 0: the solver adds its own
VKSPH_CONST SPEC_WALL_DENSITY = 11;   // WALL_DENSITY_*: the density wall particles stand in for
VKSPH_CONST SPEC_INTEGRATE_ACCELERATION = 12; // 1: integrate does v += dt a; 0: the solver already did (DFSPH)
VKSPH_CONST SPEC_WALL_FRICTION = 13;  // 1: wall particles take part in the artificial viscosity (fluid.artificial_wall_friction)
// Issue #16 items 5 and 6, short-range pair forces whose constants are B_PAIR_FORCES (PAIR_* bits):
VKSPH_CONST SPEC_PAIR_FORCES = 14;    // PAIR_* bits; 0: none (fluid.artificial_pressure, fluid.adhesion)
VKSPH_CONST PAIR_ARTIFICIAL_PRESSURE = 1u; // compute_forces: R (f^4 - 1)+ between fluid pairs closer than dx (Monaghan 2000)
VKSPH_CONST PAIR_ADHESION = 2u;            // add_surface_tension: the walls' adhesion (Akinci, Akinci & Teschner 2013)
// Issue #18, the transport-velocity formulation (fluid.shifting = "transport_velocity", Adami et al. 2013):
VKSPH_CONST SPEC_TRANSPORT_VELOCITY = 16; // 1: compute_forces adds div A / rho, integrate advects with v + dt a_b
// Bodies and open faces (issue 19):
VKSPH_CONST SPEC_WALL_CONSTRAINT = 21; // 1: PCISPH/DFSPH wall particles solve a density constraint of their own (*.wall_constraint)
VKSPH_CONST SPEC_OPEN_FACES = 24;     // bit 2a: the low face of axis a has no wall (outflow), bit 2a + 1: the high face
VKSPH_CONST SPEC_BODIES_MOVE = 18;    // 1: a [[body]] moves: boundary particles have a velocity (B_BOUNDARY_VELOCITY) and are re-sorted every step
VKSPH_CONST SPEC_BODIES_TURN = 17;    // 1: a [[body]] turns (rotate, flap, a table with angles): compute_wall_pressure turns head_b with it (B_BODY_REST_OFFSET)
// Issue #20, the step's neighbour lists (simulation.neighbour_lists, shaders/glsl/neighbour_lists.glsl):
VKSPH_CONST SPEC_NEIGHBOUR_LISTS = 22; // 1: the fluid's neighbour loops read the lists build_neighbour_lists wrote after the grid

VKSPH_CONST KERNEL_CUBIC_SPLINE = 0;
VKSPH_CONST KERNEL_WENDLAND_C2 = 1;
VKSPH_CONST KERNEL_MULLER2003 = 2;
VKSPH_CONST EOS_TAIT = 0;
VKSPH_CONST EOS_LINEAR = 1;
VKSPH_CONST VISCOSITY_NONE = 0;
VKSPH_CONST VISCOSITY_LAMINAR = 1;
VKSPH_CONST VISCOSITY_ARTIFICIAL = 2;
VKSPH_CONST VISCOSITY_MULLER2003 = 3;
VKSPH_CONST BOUNDARY_PARTICLES = 0;
VKSPH_CONST BOUNDARY_REFLECT = 1;
VKSPH_CONST WALL_DENSITY_REST = 0;   // rho0 (Akinci et al. 2012, eq. 5)
VKSPH_CONST WALL_DENSITY_OWN = 1;    // the wall's own field rho_b (compute_wall_pressure)

// StepPush.flags bits.
VKSPH_CONST FLAG_EOS_PRESSURE = 1u;   // compute_density writes the EOS pressure even where the solver owns p (frame 0)
VKSPH_CONST FLAG_DIVERGENCE = 2u;     // DFSPH passes: the divergence-free solver (else the constant-density one)
VKSPH_CONST FLAG_WARM_START = 4u;     // dfsph_*_error: the step's kappa sum starts from the last step's (warm start)
VKSPH_CONST FLAG_APPLY_SUM = 8u;      // dfsph_correct_velocity: apply the kappa sum of the last step (warm start)
VKSPH_CONST FLAG_WALL_SHARE = 32u;    // dfsph_wall_factor: (re)compute the walls' share of rho_b (set-up; every step when bodies move)

// Sentinels.
VKSPH_CONST KEY_OUTSIDE = 0xFFFFFFFFu;  // cell key of a particle outside the grid (sorts last)
VKSPH_CONST CELL_EMPTY = 0xFFFFFFFFu;   // cell_start of an empty cell
VKSPH_CONST NO_PARTICLE = 0xFFFFFFFFu;  // "no particle" in the guard

// Guard bits (Stats.bad_pass): the pass that produced a non-finite value.
VKSPH_CONST BAD_DENSITY = 1u;       // compute_density
VKSPH_CONST BAD_FORCES = 2u;        // compute_forces
VKSPH_CONST BAD_INTEGRATE = 4u;     // integrate
VKSPH_CONST BAD_PCISPH = 8u;        // pcisph_correct_pressure / pcisph_pressure_force
VKSPH_CONST BAD_DFSPH = 16u;        // dfsph_compute_factor / dfsph_*_error / dfsph_correct_velocity
VKSPH_CONST BAD_SHIFT = 32u;        // compute_shift / apply_shift

// Descriptor bindings: names for buffers, shared by every pass. Each pipeline's layout holds only the
// bindings its shader declares, pushed per dispatch (VK_KHR_push_descriptor; lavapipe pushes at most
// 32 per pass), so the contract may name up to BINDING_COUNT. DFSPH's arrays share PCISPH's and
// WCSPH's slots 26, 27, 29 and 31 (a run binds one solver's).
VKSPH_CONST BINDING_COUNT = 64;
VKSPH_CONST B_PARAMS = 0;            // SimParams
VKSPH_CONST B_POSITION = 1;          // real4, w = 1 active / 0 lost
VKSPH_CONST B_VELOCITY = 2;          // real4
VKSPH_CONST B_ACCELERATION = 3;      // real4
VKSPH_CONST B_DENSITY = 4;           // real
VKSPH_CONST B_PRESSURE = 5;          // real
VKSPH_CONST B_ID = 6;                // uint stable particle id
VKSPH_CONST B_POSITION_SORTED = 7;   // reorder target
VKSPH_CONST B_VELOCITY_SORTED = 8;
VKSPH_CONST B_ID_SORTED = 9;
VKSPH_CONST B_CELL_KEY = 10;         // array A: cell key per particle
VKSPH_CONST B_PAIRS = 11;            // array B: uvec2 (key, index), sorted
VKSPH_CONST B_CELL_START = 12;       // array C: first sorted index per cell
VKSPH_CONST B_CELL_END = 13;         // one past the last sorted index per cell
VKSPH_CONST B_BOUNDARY_POSITION = 14;
VKSPH_CONST B_BOUNDARY_VOLUME = 15;
VKSPH_CONST B_BOUNDARY_CELL_START = 16;
VKSPH_CONST B_BOUNDARY_CELL_END = 17;
VKSPH_CONST B_STATS = 18;            // Stats
VKSPH_CONST B_PARTIALS = 19;         // StatsPartial per workgroup
VKSPH_CONST B_DATA = 20;             // generic primitive input/output (scan, reduce)
VKSPH_CONST B_BLOCKS = 21;           // generic primitive per-block scratch
VKSPH_CONST B_NEIGHBOUR_LIST = 22;   // list_neighbours: uint stable ids, NeighbourListPush.max_neighbours per particle
VKSPH_CONST B_NEIGHBOUR_COUNT = 23;  // list_neighbours, count_neighbours: uint neighbours per particle (sorted order)
VKSPH_CONST B_CELL_COUNT = 24;       // counting sort: particles per cell, scanned to offsets
VKSPH_CONST B_CELL_RANK = 25;        // counting sort: slot of each particle inside its cell
VKSPH_CONST B_PREDICTED_POSITION = 26; // PCISPH: real4 x* = x + dt v*, w = active
VKSPH_CONST B_PRESSURE_ACCEL = 27;   // PCISPH: real4 pressure acceleration (after pcisph_total_acceleration: the total)
VKSPH_CONST B_SOLVER_STATE = 28;     // PCISPH, DFSPH: LoopState of the running loop
VKSPH_CONST B_BOUNDARY_REST_FLUID = 29; // WCSPH walls: real4 per boundary particle (sorted): phi_b, head_b [Pa], rho_h, 0
VKSPH_CONST B_BOUNDARY_PRESSURE = 30; // WCSPH walls: real2 per boundary particle (sorted): rho_b, p_b / rho_b^2 this step
VKSPH_CONST B_BOUNDARY_PRESSURED = 31; // WCSPH walls: uint sorted index of each wall particle with phi_b > 0
VKSPH_CONST B_DFSPH_FACTOR = 26;     // DFSPH (PCISPH's slot): real alpha_i (Bender & Koschier 2017, eq. 11)
VKSPH_CONST B_DFSPH_KAPPA = 27;      // DFSPH (PCISPH's slot): real kappa_i of the current iteration
VKSPH_CONST B_DFSPH_KAPPA_SUM = 29;  // DFSPH (WCSPH's slot): real2 kappa summed over a step (density, divergence)
VKSPH_CONST B_DFSPH_KAPPA_SUM_SORTED = 31; // DFSPH (WCSPH's slot): real2 gather target of dfsph_reorder_kappa
// PCISPH/DFSPH walls with a density constraint of their own (issue #16 item 1): wall particles are
// frozen fluid particles whose compression the solvers remove too (bindings 59-62)
VKSPH_CONST B_DFSPH_WALL = 59;       // real4 per boundary particle (sorted): rho_b, alpha_b, the walls' share of rho_b, 0
VKSPH_CONST B_DFSPH_WALL_KAPPA = 60; // real per boundary particle (sorted): kappa_b of the current iteration
VKSPH_CONST B_WALL_LIST = 62;        // PCISPH, DFSPH: uint sorted index of each wall particle within the support of the domain
VKSPH_CONST B_PCISPH_WALL_REST = 59;     // PCISPH (DFSPH's slot): real per boundary particle (sorted): sum_b' psi W_bb'
VKSPH_CONST B_PCISPH_WALL_PRESSURE = 60; // PCISPH (DFSPH's slot): real2 per boundary particle (sorted): p_b, p_b / rho*_b^2
// The step's neighbour lists (issue #20 item 2): the grid's own traversal of each fluid particle's
// neighbours, recorded once after the grid is built and read by every loop until the positions move.
VKSPH_CONST B_STEP_NEIGHBOURS = 41;      // uint sorted index per slot: P.neighbour_capacity slots per fluid particle, fluid neighbours then boundary ones
VKSPH_CONST B_STEP_NEIGHBOUR_COUNT = 42; // uvec2 per fluid particle (sorted): fluid and boundary neighbours; a sum above the capacity reads the grid
VKSPH_CONST B_DFSPH_WALL_NEIGHBOURS = 43;      // DFSPH walls' constraint: uint sorted fluid index per slot, P.neighbour_capacity slots per entry of B_WALL_LIST
VKSPH_CONST B_DFSPH_WALL_NEIGHBOUR_COUNT = 63; // uvec2 per entry of B_WALL_LIST: its fluid neighbours, 0
// Radix sort of the grid (engine/gpu/primitives.h RadixSort, issue 20): bindings 52-55 are its own.
// A digit pass reads B_RADIX_IN and writes B_RADIX_OUT (the grid's pairs and the sort's scratch, in
// turn, from two Bindings tables of the sort's own).
VKSPH_CONST SPEC_RADIX_TILE = 20;   // pairs one invocation counts and scatters in order (its tile)
VKSPH_CONST B_RADIX_IN = 52;        // uvec2 (key, index) pairs read by a digit pass
VKSPH_CONST B_RADIX_OUT = 53;       // uvec2 pairs written, stable by the digit
VKSPH_CONST B_RADIX_COUNTS = 54;    // uint per (digit, tile), digit-major; scanned to first slots

// Issue #18, bindings 36-38: particle shifting (fluid.shifting, engine/shifting.cpp).
VKSPH_CONST B_SHIFT = 36;            // real4 per fluid particle (sorted): dr, w = 1 at a free surface
VKSPH_CONST B_SHIFT_VELOCITY = 37;   // real4 per fluid particle (sorted): dv = (dr . grad) v
// Moving bodies (issue 19, engine/simulation.cpp record_move_bodies): bindings 48-51.
VKSPH_CONST B_BOUNDARY_VELOCITY = 48; // real4 per boundary particle (sorted): the body's velocity there (walls 0)
VKSPH_CONST B_BODY_REFERENCE = 49;    // real4 per boundary particle (make_boundary order): position at rest, w = body (0 walls, k the k-th body)
VKSPH_CONST B_BODY_MOTION = 50;       // BodyMotion per body: the pose and velocity at the time the boundary is moved to
VKSPH_CONST B_BOUNDARY_ID = 51;       // uint per boundary particle (sorted): its make_boundary index
VKSPH_CONST B_BODY_REST_OFFSET = 46;  // WCSPH, turning bodies: real4 per boundary particle (make_boundary order): rho0 (x_b - xbar_b) at rest [kg/m^2]
// Continuity density (fluid.density = "continuity", engine/continuity.cpp).
VKSPH_CONST B_DENSITY_PREVIOUS = 38; // real per fluid particle: the last step's density, in this step's sorted order
// Pair forces (SPEC_PAIR_FORCES != 0): one real4, (R = eps |p_EOS(0)| / rho0^2, 1 / W(dx), beta 0.007 / H^(d + 1/4), 0)
VKSPH_CONST B_PAIR_FORCES = 39;
VKSPH_CONST DENSITY_DIFFUSION_NONE = 0;
VKSPH_CONST DENSITY_DIFFUSION_MOLTENI = 1;   // Molteni & Colagrossi 2009
VKSPH_CONST DENSITY_DIFFUSION_FOURTAKAS = 2; // Fourtakas et al. 2019: the hydrostatic part subtracted
// Transport velocity (fluid.shifting = "transport_velocity", engine/shifting.cpp), bindings 44-47.
VKSPH_CONST B_TRANSPORT_ACCELERATION = 44; // real4 per fluid particle (sorted): a_b, the background pressure's acceleration

// Surface tension (fluid.surface_tension, engine/surface_tension.cpp; issue #16 item 6): bindings
// 40-43 and spec constant 15 are its own (14 is the artificial pressure's). Values of SPEC_SURFACE_TENSION:
VKSPH_CONST SURFACE_TENSION_NONE = 0;
VKSPH_CONST SURFACE_TENSION_BECKER2007 = 1; // cohesion a_i -= kappa sum_j V_j W r_ij (uncalibrated, kept for comparison)
VKSPH_CONST SURFACE_TENSION_CSF = 2;        // continuum surface force (Brackbill et al. 1992), calibrated
VKSPH_CONST B_COLOUR_GRADIENT = 40;  // real4 per fluid particle (sorted): grad c_i, w = 1 where it is a surface normal
#ifdef __cplusplus
inline constexpr double CSF_NORMAL_MIN = 0.4;  // a surface particle: |grad c_i| H >= this (H the support radius)
#else
const float CSF_NORMAL_MIN = 0.4;
#endif

// Push constants: one struct per pass family. A pass reads its family's struct as `pc`
// (shaders/glsl/common.glsl: StepPush, unless the shader defines VKSPH_PUSH to another name before
// including it); the host fills the same struct, and gpu::Stream::dispatch refuses one whose size is
// not the pass's block. 4-byte scalars only (std430 = C++ layout); Vulkan guarantees 128 bytes.

// The time step's passes, and every pass that needs only its element count (scans, reductions,
// reorders, surfaces, probes' sampling).
struct StepPush {
  uint n;      // elements of the dispatch: invocations past n do nothing
  uint dt_lo;  // dt as float64 bits (low, high), read by float64 pipelines (push_dt)
  uint dt_hi;
  float dt;    // dt rounded to float32, read by float32 pipelines (push_dt)
  uint flags;  // FLAG_* bits
};

// hash_particles: the cell key of every particle and the (key, index) pairs the grid sorts.
struct HashPush {
  uint n;           // particles hashed
  uint pair_count;  // pairs written: n, padded with KEY_OUTSIDE to a power of two for the bitonic sort
};

// bitonic_sort: 1..3 consecutive compare-exchange stages of one block size (Batcher 1968).
struct BitonicPush {
  uint n;       // pairs sorted (a power of two)
  uint block;   // k: the size of the runs sorted in alternating directions
  uint stride;  // j: distance of the pairs the first stage compares; each next stage halves it
  uint stages;  // stages in this dispatch (1..3)
};

// count_cells, scatter_cells, rank_cells: the counting sort of the grid.
struct CountingSortPush {
  uint n;            // particles
  uint outside_bin;  // the bin of KEY_OUTSIDE, after the cells' bins: the cell count (counting_bin)
};

// radix_count_digits, radix_scatter_digits: one digit pass of the grid's LSD radix sort.
struct RadixDigitPush {
  uint n;            // pairs
  uint outside_bin;  // the bin of KEY_OUTSIDE: key bins - 1 (counting_bin)
  uint digit_shift;  // the digit of a bin is (bin >> digit_shift) & (2^digit_bits - 1)
  uint digit_bits;
};

// list_neighbours: the neighbour lists of the grid tests.
struct NeighbourListPush {
  uint n;               // particles
  uint max_neighbours;  // list entries per particle (neighbours past it are counted, not listed)
};

// finish_probes: one value per probe into one slot of the probe ring.
struct ProbeRingPush {
  uint n;          // probes, also the values per ring slot
  uint ring_slot;  // the slot written: the sample's index in the batch not yet read back
};

// surface_list_sources: the source edge of every vertex and the source cell of every triangle.
struct SurfaceSourcesPush {
  uint n;             // rows of SURFACE_BRICK grid points (SURFACE_BRICK_ROWS per brick)
  uint vertex_total;  // vertices of every brick: the end of the last brick's vertex range
  uint triangle_end;  // vertices + triangles: the end of the last brick's triangle range (scanned after the vertices)
};

// bench_fma_rate: the arithmetic probe of `vksph bench`.
struct BenchFmaPush {
  uint n;       // invocations
  uint rounds;  // rounds of 8 vec4 fused multiply-adds per invocation
};

// Stats block: the one small readback per step. Maxima are float bits (non-negative floats
// order like uints); the host converts. Cleared at the start of each step.
struct Stats {
  uint max_speed2_bits;      // max |v|^2 over active fluid particles (float bits)
  uint max_accel2_bits;      // max |a|^2
  uint max_compression_bits; // max(rho/rho0 - 1, 0)
  uint max_compression_id;   // stable id of that particle
  float sum_compression;     // sum over active particles (ordered reduction)
  float kinetic_energy;      // 1/2 sum m v^2
  float potential_energy;    // -sum m g.x
  uint active_count;
  uint lost_count;           // particles inactive (left the domain)
  uint bad_pass;             // BAD_* bits
  uint bad_id;               // smallest stable id with a non-finite value
  uint outside_low[3];       // particles outside the grid per face (min side), this step
  uint outside_high[3];      // (max side)
  uint outflow_count;        // particles that left through an open face this step
};

// One workgroup's part of the stats reduction (ordered: the final pass sums in group order).
struct StatsPartial {
  uint max_speed2_bits;
  uint max_accel2_bits;
  uint max_compression_bits;
  uint max_compression_id;
  float sum_compression;
  float kinetic_energy;
  float potential_energy;
  uint active_count;
};

// A solver loop's state on the device (PCISPH, DFSPH's two solvers): the exit test runs on the GPU,
// so iterations recorded past convergence return at once; the host reads it between batches.
struct LoopState {
  uint iterations;           // iterations done this step
  uint converged;            // 1: error <= eta after min_iterations, or max_iterations reached
  uint max_error_bits;       // max predicted compression of the last iteration (float bits)
  float mean_error;          // mean predicted compression of the last iteration
};

// Scene constants of a run (the model), std430. REAL / REAL4 are float/Float4 or double/Double4.
#define VKSPH_SIM_PARAMS_FIELDS(REAL, REAL4)                                                     \
  REAL4 domain_min;     /* fluid domain [m] */                                                   \
  REAL4 domain_max;                                                                              \
  REAL4 grid_min;       /* neighbour grid origin [m] (domain extended by the wall layers) */     \
  REAL4 cell_size;      /* per axis, >= support radius */                                        \
  REAL4 gravity;        /* [m/s^2] */                                                            \
  REAL support;         /* kernel support radius H [m] */                                        \
  REAL kernel_norm;     /* W normalisation for the chosen kernel and dimension */                \
  REAL kernel_grad_norm;/* grad W normalisation */                                               \
  REAL kernel_lap_norm; /* Laplacian normalisation (Muller 2003 viscosity kernel) */             \
  REAL mass;            /* fluid particle mass [kg] */                                           \
  REAL rest_density;    /* rho0 [kg/m^3] */                                                      \
  REAL eos_stiffness;   /* Tait B = rho0 c^2 / 7, or linear k = c^2 */                           \
  REAL speed_of_sound;  /* c [m/s] */                                                            \
  REAL viscosity;       /* kinematic nu [m^2/s] */                                               \
  REAL artificial_alpha;                                                                         \
  REAL restitution;                                                                              \
  REAL boundary_volume; /* Akinci 2012 volume of a wall particle on the fluid lattice [m^d] */   \
  REAL wall_thickness;  /* wall_layers * spacing: beyond it a particle has left the domain [m] */ \
  REAL surface_tension; /* BT 2007: kappa [1/s^2]; CSF: sigma [N/m] (engine/surface_tension.cpp) */   \
  REAL pcisph_delta;    /* PCISPH delta * dt^2 (Solenthaler & Pajarola 2009, eq. 8), prototype */ \
  REAL pcisph_eta;      /* PCISPH max_density_error, fraction of rho0 */                         \
  REAL dfsph_density_eta;    /* DFSPH max_density_error: mean compression, fraction of rho0 */   \
  REAL dfsph_divergence_eta; /* DFSPH max_divergence_error: mean max(Drho/Dt, 0) dt / rho0 */     \
  REAL dfsph_alpha_max;      /* DFSPH: alpha of a full prototype neighbourhood, the cap of alpha_i */ \
  REAL shift_coefficient;    /* shifting A of D = A h |v| dt (Skillen et al. 2013) */            \
  REAL shift_max;            /* shifting cap on |dr| [m] */                                      \
  REAL shift_surface_threshold; /* free surface where div r < this */                           \
  REAL shift_spacing;        /* dx: Lind 2012's W(dx) of the anti-clustering term */              \
  REAL density_diffusion;    /* delta h c of the continuity equation's diffusion term */          \
  REAL transport_background_pressure; /* p_b of the transport velocity (Adami et al. 2013) [Pa] */ \
  uint grid_dim_x;                                                                               \
  uint grid_dim_y;                                                                               \
  uint grid_dim_z;                                                                               \
  uint cell_count;                                                                               \
  uint fluid_count;                                                                              \
  uint boundary_count;                                                                           \
  uint pcisph_min_iterations;                                                                    \
  uint pcisph_max_iterations;                                                                    \
  uint pcisph_error_mean;  /* 1: the exit test uses the mean compression, 0: the max */          \
  uint dfsph_min_iterations;                                                                     \
  uint dfsph_max_iterations;                                                                     \
  uint density_diffusion_mode; /* DENSITY_DIFFUSION_* */                                           \
  uint neighbour_capacity; /* slots per fluid particle of the step's neighbour lists (0: none) */

#ifdef __cplusplus
struct SimParamsF { VKSPH_SIM_PARAMS_FIELDS(float, Float4) };
struct SimParamsD { VKSPH_SIM_PARAMS_FIELDS(double, Double4) };
}  // namespace vksph::gpu
#endif

// A moving body's rigid motion at one time (engine/bodies.h rigid_motion): a particle at rest at x0
// is at R x0 + translation, moving at velocity + angular_velocity x (x - centre). The host computes
// R (no trigonometry on the device: float64 GLSL has none).
#define VKSPH_BODY_MOTION_FIELDS(REAL4)                                                          \
  REAL4 rotation_x;       /* rows of R */                                                        \
  REAL4 rotation_y;                                                                              \
  REAL4 rotation_z;                                                                              \
  REAL4 translation;      /* [m] */                                                              \
  REAL4 velocity;         /* of the centre [m/s] */                                              \
  REAL4 angular_velocity; /* omega times the unit axis [rad/s] */                                \
  REAL4 centre;           /* the pivot where it is now [m] */

#ifdef __cplusplus
namespace vksph::gpu {
struct BodyMotionF { VKSPH_BODY_MOTION_FIELDS(Float4) };
struct BodyMotionD { VKSPH_BODY_MOTION_FIELDS(Double4) };
}  // namespace vksph::gpu
#endif

// ---- Probes (engine/probes.cpp: shaders/sample_probe_points.comp, finish_probes.comp) ------------
#ifdef __cplusplus
namespace vksph::gpu {
#endif
// Bindings 32-35 are the probes' (per-pass push descriptors: a pipeline holds only what it declares).
VKSPH_CONST B_PROBE_POINTS = 32;       // real4[2] per point: (x, level above the floor), (dA n, dz)
VKSPH_CONST B_PROBE_POINT_VALUES = 33; // real4 per point: S_f, sum V0 (p_j + rho_j g.(x - x_j)) W, |sum V0 v_j W|, S_w
VKSPH_CONST B_PROBE_TABLE = 34;        // ProbeEntry per probe
VKSPH_CONST B_PROBE_RING = 35;         // real4 per probe per ring slot: the value (x) or the force (xyz)
VKSPH_CONST PROBE_PRESSURE = 0;        // ProbeEntry.kind: the scene's ProbeKind
VKSPH_CONST PROBE_VELOCITY = 1;
VKSPH_CONST PROBE_HEIGHT = 2;
VKSPH_CONST PROBE_FORCE = 3;
VKSPH_CONST PROBE_HEIGHT_THRESHOLD = 0; // ProbeEntry.height: the scene's HeightDefinition
VKSPH_CONST PROBE_HEIGHT_INTEGRATED = 1;
VKSPH_CONST FLAG_PRESSURE_PRESORT = 16u; // sample_probe_points: pressure is in the order before the step's re-sort (B_PAIRS)

struct ProbeEntry {
  uint first_point;
  uint point_count;
  uint kind;    // PROBE_*
  uint height;  // PROBE_HEIGHT_*
};
#ifdef __cplusplus
}  // namespace vksph::gpu
#endif

// ---- Surfaces (vksph surface: engine/surface, shaders/surface_*.comp) ----------------------
#ifdef __cplusplus
namespace vksph::gpu {
#endif
// The marching-cubes grid is sparse: bricks of SURFACE_BRICK^3 points; a brick's point (x, y, z)
// is point x + 8 (y + 8 z) of its 512. Surface passes reuse binding slots under these names.
VKSPH_CONST SURFACE_BRICK = 8;
VKSPH_CONST SURFACE_BRICK_POINTS = 512;
VKSPH_CONST SURFACE_BRICK_ROWS = 64;          // rows of SURFACE_BRICK points along x per brick
VKSPH_CONST SURFACE_NO_BRICK = 0xFFFFFFFFu;   // brick_neighbours: that brick is not in the band
VKSPH_CONST SURFACE_FIELD_TILES = 16;         // surface_compute_field: tiles of 4 x 4 x 2 points per brick
VKSPH_CONST SURFACE_TABLE_STRIDE = 16;        // uints per case: 15 packed triangles, then the count
VKSPH_CONST SURFACE_VELOCITY = 1u;            // SurfaceParams.flags: interpolate velocity at vertices
VKSPH_CONST B_SURFACE_FIELD = 4;              // float per grid point (normalised density)
VKSPH_CONST B_SURFACE_CELL_INFO = 5;          // uint per point: bits 0-2 crossed +x/+y/+z edges, 8-15 cube case
VKSPH_CONST B_SURFACE_VERT_OFFSET = 3;        // uint per point: vertex count, then offset inside its brick
VKSPH_CONST B_SURFACE_TRI_OFFSET = 6;         // uint per cell: triangle count, then offset inside its brick
VKSPH_CONST B_SURFACE_BRICK_TOTALS = 9;       // uint[2 * bricks]: vertex then triangle totals, scanned
VKSPH_CONST B_SURFACE_VERTEX_SOURCE = 20;     // uint per vertex: 4 * point + axis of its grid edge
VKSPH_CONST B_SURFACE_TRIANGLE_SOURCE = 23;   // uint per triangle: 16 * point + index in its cell's case
VKSPH_CONST B_SURFACE_BRICK_COORD = 14;       // ivec4 per brick: brick coordinates
VKSPH_CONST B_SURFACE_BRICK_NEIGHBOURS = 15;  // uint[27] per brick: brick at (i%3, i/3%3, i/9) - 1
VKSPH_CONST B_SURFACE_TABLE = 16;             // uint[256 * SURFACE_TABLE_STRIDE]: the case table
VKSPH_CONST B_SURFACE_VERTICES = 17;          // vec4 per vertex
VKSPH_CONST B_SURFACE_NORMALS = 18;           // vec4 per vertex
VKSPH_CONST B_SURFACE_TRIANGLES = 19;         // uint[3] per triangle
VKSPH_CONST B_SURFACE_VERTEX_VELOCITY = 22;   // vec4 per vertex
// Anisotropic kernels (Yu & Turk 2013), per particle in hashed-cell (sorted) order.
VKSPH_CONST SURFACE_ANISOTROPIC = 2u;         // SurfaceParams.flags: the field sums anisotropic kernels
VKSPH_CONST SURFACE_BOX_CELLS = 4u;           // SurfaceParams.flags: cell keys are the box's linear index (no wrap)
VKSPH_CONST B_SURFACE_CENTRES = 26;           // vec4 per particle: smoothed centre (eq. 6), w = kernel reach [m]
VKSPH_CONST B_SURFACE_ANISOTROPY = 27;        // vec4[2] per particle: G (xx, yy, zz, det G), (xy, xz, yz, 0) [1/m]
VKSPH_CONST B_SURFACE_REACH = 28;             // uint: max over particles of reach + centre shift (float bits)

// Constants of one surface reconstruction, std430, float32.
#define VKSPH_SURFACE_PARAMS_FIELDS(VEC4)                                                        \
  VEC4 origin;            /* position of grid point (0, 0, 0) [m] */                             \
  float cell_size;        /* marching-cubes cell edge [m] */                                     \
  float support;          /* kernel support radius r [m] = neighbour cell edge */                \
  float iso;              /* iso value of the normalised density */                              \
  float kernel_norm;      /* cubic spline 8 / (pi r^3) */                                        \
  float kernel_grad_norm; /* its derivative's 48 / (pi r^4) */                                   \
  float volume;           /* particle volume spacing^3 [m^3] */                                  \
  uint brick_count;                                                                              \
  uint particle_count;                                                                           \
  uint hash_size;         /* neighbour-cell table size */                                        \
  uint flags;             /* SURFACE_* bits */                                                   \
  uint hash_dim_x;        /* neighbour cells along x and y of the particles' box */              \
  uint hash_dim_y;                                                                               \
  float aniso_radius;     /* Yu & Turk 2013: covariance neighbourhood r_c [m] */                 \
  float aniso_lambda;     /* centre smoothing lambda (eq. 6) */                                  \
  float aniso_kr;         /* largest / smallest axis at most k_r */                              \
  float aniso_ks;         /* k_s over the full neighbourhood's variance (C in units of r_c^2) */ \
  float aniso_kn;         /* isolated particles: Sigma = k_n I */                                \
  float aniso_max_axis;   /* largest Sigma axis at most this (the band's bound) */               \
  uint aniso_min_neighbours; /* N_eps: anisotropic above this many neighbours */                 \
  float reach;            /* field gather radius [m]: max reach + centre shift */                \
  float hash_cell;        /* neighbour cell edge [m] */                                          \
  uint hash_dim_z;        /* neighbour cells along z of the particles' box */

#ifdef __cplusplus
struct SurfaceParams { VKSPH_SURFACE_PARAMS_FIELDS(Float4) };
}  // namespace vksph::gpu
#endif

#endif
