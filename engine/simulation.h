// engine::Simulation: the plan (passes and buffers built from the scene) and the state on the
// device; one step is one command buffer, read back as one small stats block.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/fields.h"
#include "engine/grid.h"
#include "engine/model.h"
#include "engine/particles.h"
#include "engine/probes.h"
#include "engine/frame.h"
#include "engine/solver.h"

namespace vksph {

// The plan of a scene: the passes that set up frame 0 and that one step records, and every device
// buffer, all taken from a dry run of the very code that allocates and records (a planning context).
struct PlanBuffer {
  std::string name;
  uint64_t bytes = 0;
  bool per_particle = true;  // scales with the fluid particle count
};

struct Plan {
  std::vector<std::string> setup_passes;  // once, before the first step
  std::vector<std::string> step_passes;   // every step, in order
  std::vector<std::string> probe_passes;  // after a step next to a probe sample time (and frame 0)
  std::vector<PlanBuffer> buffers;
  uint32_t fluid = 0, boundary = 0;
  uint64_t total_bytes() const;
  double fluid_bytes_per_particle() const;  // device bytes per fluid particle (per-particle buffers)
};

// Builds the plan of a scene without touching the device (vksph check, memory refusal).
Plan make_plan(const Model& m, uint32_t fluid, uint32_t boundary, uint32_t workgroup_size);
// A stream's log as a plan lists it: a run of one pass as "name xN", a marked loop as its label
// and its first iteration's passes in brackets.
std::vector<std::string> compact_pass_log(const std::vector<std::string>& log);

struct StepStats {
  double max_speed = 0, max_accel = 0;
  double max_compression = 0, mean_compression = 0;  // max(rho/rho0 - 1, 0)
  uint32_t max_compression_id = 0;
  double kinetic_energy = 0, potential_energy = 0;
  uint32_t active = 0, lost = 0;      // lost: inactive, less the outflow
  uint64_t outflow = 0;                // particles that left through open faces since the start
  uint32_t bad_pass = 0, bad_id = 0;  // guard: BAD_* bits and the stable id
  std::array<uint32_t, 6> outside{};  // particles outside the grid: -x, +x, -y, +y, -z, +z
  SolverStepStats solver;             // the solver's own columns (iterations, its loop's error)
};

// The fluid's force on a body and its torque about the body's pivot (engine/bodies.h), from the
// last step's state; valid (finite) where the solver's wall term is compute_forces' (WCSPH), NaN else.
struct BodyLoad {
  Vec3 force{}, torque{};
};

struct TimeStepChoice {
  double dt = 0;
  std::string limit;  // cfl_velocity | force | viscous | acoustic | max_dt | fixed
};

// A particle's full state, for guard messages.
struct ParticleProbe {
  uint32_t id = 0;
  Vec3 position{}, velocity{};
  double density = 0, pressure = 0;
};

class Simulation {
 public:
  // fluid: explicit initial particles (tests, resume); default: the scene's lattice. Refuses a scene
  // that does not fit in device memory (gpu::OutOfDeviceMemory) before allocating anything.
  Simulation(gpu::Context& ctx, const Model& model, bool timing = false, const ParticleSet* fluid = nullptr);
  ~Simulation();

  const Model& model() const { return model_; }
  const Plan& plan() const { return plan_; }
  const Solver& solver() const { return *solver_; }
  uint32_t fluid_count() const { return fluid_count_; }
  uint32_t boundary_count() const { return boundary_count_; }

  // Checkpointed per-particle arrays by field name, raw bytes in device order.
  using FieldState = std::map<std::string, std::vector<uint8_t>>;
  // Uploads a state (sorted or not) and computes density, pressure and forces for it (frame 0), the
  // moving bodies at time();
  // saved: a checkpoint's checkpointed fields, in the order of `position`.
  void set_state(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                 const std::vector<uint32_t>& ids, const std::vector<uint8_t>& active,
                 const FieldState* saved = nullptr);
  void initialize();  // the scene's initial particles
  // One step of size dt: the solver's step (up to the new positions), the grid, density, forces, stats.
  void step(double dt);
  // Only the shifting passes of a step (fluid.shifting) at the current state, with step size dt: what
  // a step ends with, for the oracle tests; the step's statistics keep their values (plus its guard bits).
  void shift(double dt);

  const StepStats& stats() const { return stats_; }
  TimeStepChoice next_dt() const;
  double time() const { return time_; }
  uint64_t steps() const { return steps_; }
  void set_clock(double time, uint64_t steps);
  // Outflow through open faces so far (a checkpoint's "outflow" blob); lost = inactive - outflow.
  uint64_t outflow() const { return outflow_; }
  void set_outflow(uint64_t n);
  // The passes the last set_state and the last step recorded, compacted as the plan lists them.
  const std::vector<std::string>& recorded_setup_passes() const { return setup_log_; }
  const std::vector<std::string>& recorded_step_passes() const { return step_log_; }
  const std::vector<std::string>& recorded_probe_passes() const { return probe_log_; }

  // Probes (scenes with [[probe]]): rows up to the last sampled step, the sampling state for a
  // checkpoint and its restore (after restore_raw_state), and a measurement of the current state.
  std::vector<ProbeRow> take_probe_rows();
  std::vector<uint8_t> probe_state() const;
  void sample_probes_for_checkpoint();  // before probe_state: the current state as the last sample
  void restore_probe_state(const std::vector<uint8_t>& bytes);
  std::vector<double> measure_probes();
  const ProbeSampler* probes() const { return probes_.get(); }

  // Particle data in id order: always id, velocity, density, pressure, then the scene's extras.
  io::Frame frame(uint64_t index) const;
  // The wall, obstacle and body particles in make_boundary order (with moving bodies: where they are
  // now, and their velocity), `body`: 0 walls and obstacles, k the k-th body.
  io::Frame boundary_frame(uint64_t index = 0) const;
  bool moving_boundary() const { return model_.bodies_move && boundary_count_ > 0; }
  // Per scene body: the reaction of compute_forces' wall pressure term, m_i psi (p_i/rho_i^2 +
  // p_b/rho_b^2) grad W(x_i - x_b), summed over its particles (Akinci et al. 2012, eq. 10), on the host.
  std::vector<BodyLoad> body_loads() const;
  std::optional<ParticleProbe> find_particle(uint32_t id) const;
  // Raw state in device order, for checkpoints: positions with w (active), velocities, ids.
  std::vector<uint8_t> raw_state(const std::string& which) const;
  // The evolved arrays the field table marks checkpointed (continuity density, DFSPH's warm start),
  // by name, in device order (that of raw_state).
  FieldState checkpointed_fields() const;
  // Restores a checkpoint (fields: what checkpointed_fields gave); moving bodies are placed at time(),
  // so set the clock first. Returns the checkpointed arrays
  // that `fields` lacks (a checkpoint of an older vksph); then none is restored, they are recomputed
  // as at a start, and the resumed run is not bitwise equal to a straight one.
  std::vector<std::string> restore_raw_state(const std::vector<uint8_t>& position, const std::vector<uint8_t>& velocity,
                                             const std::vector<uint8_t>& id, const FieldState& fields = {});

  // Stable ids of the neighbours of every particle (by stable id), through the GPU grid;
  // a list longer than max_per_particle ends with UINT32_MAX.
  std::vector<std::vector<uint32_t>> neighbour_lists(uint32_t max_per_particle) const;
  // simulation.neighbour_lists: the step's lists as build_neighbour_lists left them, per stable id:
  // fluid neighbours (stable ids, self included) and boundary neighbours (make_boundary indices), in
  // list order, the slots a particle has; the counts it wrote (their sum above the capacity: the grid serves it).
  struct StepNeighbours {
    std::vector<uint32_t> fluid, boundary;
    uint32_t fluid_count = 0, boundary_count = 0;
  };
  std::vector<StepNeighbours> step_neighbour_lists() const;
  const std::map<std::string, double>& pass_ms() const;
  // Mean GPU milliseconds per step for each pass, over the timed steps (every 8th).
  std::map<std::string, double> pass_ms_per_step() const;
  gpu::Context& context() { return *ctx_; }
  const ParticleBuffers& fluid_buffers() const { return fluid_; }
  const NeighbourGrid& fluid_grid() const { return grid_; }
  const gpu::Bindings& fluid_bindings() const { return fluid_set_; }
  const PassConfig& pass_config() const { return cfg_; }
  const FieldStore& fields() const { return fields_; }

 private:
  struct Start;  // the particles and counts a simulation starts from
  Simulation(gpu::Context& ctx, const Model& model, bool timing, Start&& start);
  friend Plan make_plan(const Model&, uint32_t, uint32_t, uint32_t);
  static Start start_of(gpu::Context& ctx, const Model& model, const ParticleSet* given);

  StepEnv env();
  void upload_params();
  void bind_fluid(gpu::Bindings& set) const;
  void record_clear_stats();
  void read_stats();
  gpu::StepPush step_push(double dt) const;
  // Moving bodies: each body's gpu::BodyMotion at time t into the body_motion table (a few bytes,
  // before the step's command buffer), and the move pass with the boundary grid's re-sort.
  void upload_body_motion(double t);
  void record_move_bodies();
  std::vector<Vec3> boundary_now() const;  // boundary positions in make_boundary order, as they are now

  gpu::Context* ctx_;
  Model model_;
  std::unique_ptr<Solver> solver_;
  SolverTraits traits_;
  PassConfig cfg_;
  uint32_t real_bytes_;
  uint32_t fluid_count_ = 0, boundary_count_ = 0;
  uint32_t partial_count_ = 1;
  std::vector<Vec3> boundary_positions_;
  std::vector<uint32_t> boundary_body_;  // per boundary particle: 0 walls and obstacles, k the k-th body
  ParticleSet initial_fluid_;
  Plan plan_;
  double time_ = 0;
  uint64_t steps_ = 0;
  uint64_t outflow_ = 0;
  double body_time_ = 0;  // the time the moving bodies' pose is of
  StepStats stats_;
  bool timing_ = false;
  uint64_t timed_steps_ = 0;
  bool pressure_sort_stale_ = false;  // pressure is in the order before the last re-sort (traits)
  std::vector<std::string> setup_log_, step_log_, probe_log_;

  gpu::Buffer params_, stats_buf_, partials_;
  ParticleBuffers fluid_, boundary_;
  NeighbourGrid grid_, boundary_grid_;
  FieldStore fields_;                 // every other array: the field table's rows that exist
  gpu::Bindings fluid_set_, boundary_set_;
  std::unique_ptr<ProbeSampler> probes_;  // the scene's [[probe]]s, their passes and ring buffer
  gpu::Stream stream_;
};

const char* bad_pass_name(uint32_t bits);

}  // namespace vksph
