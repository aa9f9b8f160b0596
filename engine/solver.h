// The Solver interface: a solver records its step as a list of dispatches on a StepEnv and owns
// its scratch buffers (its rows of the field table). Its row in the registry
// (engine/solver_registry.h) names it and makes it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/fields.h"
#include "engine/gpu/context.h"
#include "engine/grid.h"
#include "engine/model.h"
#include "engine/solver_registry.h"

namespace vksph {

// A solver's own columns of a step's statistics (log.csv, bench, the guard).
struct SolverStepStats {
  int iterations = 0;      // solver iterations this step (0 for a solver without a loop)
  double error = 0;        // the loop's final error in the norm its exit test uses (fraction of rho0)
  double max_error = 0, mean_error = 0;
  bool failed = false;     // the loop ended at its iteration cap above its tolerance
  std::vector<double> columns;  // the values of Solver::log_columns(), in their order
};

// What a solver records with: the run's stream, pipelines, the fluid set (every buffer bound at
// its contract binding) and the shared stages of the step.
struct StepEnv {
  gpu::Context& ctx;
  gpu::Stream& stream;
  const Model& model;
  const PassConfig& cfg;
  const gpu::Bindings& fluid_set;
  FieldStore& fields;
  const NeighbourGrid& grid;
  const ParticleBuffers& particles;
  uint32_t fluid_count = 0, boundary_count = 0;
  uint32_t partial_count = 0;  // workgroups of the stats reduction
  uint32_t real_bytes = 4;
  // set_state from a checkpoint: the fields table's checkpointed rows hold the saved state, in the
  // order of the uploaded positions (so a setup that sorts must carry them along, as a step does)
  bool resumed = false;
  // Moving bodies (model.bodies_move): records the move of the boundary to the step's end (its pose at
  // t + dt, shaders/move_bodies.comp) and the re-sort of its grid; empty otherwise.
  std::function<void()> move_bodies;

  void dispatch(std::string_view pass, const gpu::StepPush& p, uint64_t invocations) const;
  void dispatch_groups(std::string_view pass, const gpu::StepPush& p, uint32_t groups) const;
  // hash -> sort -> ranges -> reorder of the fluid (the seed lecture's arrays A, B, C)
  void build_grid() const;
  // simulation.neighbour_lists: each fluid particle's neighbours through the grid just built, listed
  // for the loops that run before the positions move (build_grid records it; again after a shift)
  void record_neighbour_lists() const;
  // Where a solver's positions reach t + dt: the moving bodies go there too (nothing without them).
  void record_move_bodies() const {
    if (move_bodies) move_bodies();
  }
  // reduce_stats, finish_stats: the step's one small readback
  void record_stats(const gpu::StepPush& p) const;
  // A solver loop whose exit test runs on the device (iterations recorded past convergence return at
  // once): `iteration` records one iteration, in batches of `first` and then 4 per host check, which
  // reads `state` (a gpu::LoopState) between batches; at most max_iterations. The stream's log marks
  // the loop as `label` and each iteration, so a plan lists the body once. Returns the final state.
  gpu::LoopState record_loop(const std::string& label, uint32_t max_iterations, uint32_t first,
                             const gpu::Buffer& state, const std::function<void()>& iteration) const;
};

// A number in a solver's messages (%.9g, as log.csv writes it).
std::string solver_number(double v);

// The wall-constraint list of PCISPH and DFSPH (particles.h walls_within_reach) uploaded into
// `list`; returns its length, the invocations of the wall passes.
uint32_t upload_wall_list(const StepEnv& e, const std::vector<Vec3>& boundary, const std::vector<uint32_t>& order,
                          gpu::Buffer& list);

class Solver {
 public:
  virtual ~Solver() = default;

  // Buffers of its own (rows of the field table, allocated and bound with the shared ones).
  virtual std::vector<FieldRow> fields() const { return {}; }
  // Specialization constants of its own (only those it sets; the others keep the shaders' defaults).
  virtual gpu::SpecValues spec_constants() const { return {}; }
  // Its members of the scene constants (SimParams).
  virtual void fill_params(gpu::SimParamsF&) const {}
  virtual void fill_params(gpu::SimParamsD&) const {}
  // Host data its passes need once the boundary grid is sorted; order[k] = make_boundary index of
  // sorted boundary particle k (with moving bodies the identity: the boundary is re-sorted every step,
  // so such data stay in make_boundary order and a pass reads them through B_BOUNDARY_ID). Not called
  // when the context only plans.
  virtual void prepare(const StepEnv&, const std::vector<Vec3>& /*boundary*/, const std::vector<uint32_t>& /*order*/) {}
  // The dynamics at the current positions: grid, density, forces, stats (frame 0 and every step).
  virtual void record_dynamics(const StepEnv& e, const gpu::StepPush& p) = 0;
  // Frame 0 (and a restored state): the dynamics, after whatever the solver must clear first.
  virtual void record_setup(const StepEnv& e, const gpu::StepPush& p) { record_dynamics(e, p); }
  // One step of size dt (push carries dt): everything up to the new positions, then the dynamics.
  virtual void record_step(const StepEnv& e, const gpu::StepPush& p) = 0;
  // Its statistics after the step's submit, and the names of its extra log.csv columns.
  virtual SolverStepStats finish_step() { return {}; }
  virtual std::vector<std::string> log_columns() const { return {}; }
  // Consecutive failed steps after which the guard stops the run (0: never), and its words for it.
  virtual int max_failed_steps() const { return 0; }
  virtual std::string failure(int /*consecutive*/) const { return ""; }
  virtual std::string warning(const SolverStepStats&) const { return ""; }
  // The pass the guard names when the solver fails.
  virtual const char* failing_pass() const { return ""; }
  // Lines for vksph check (its constants and settings).
  virtual std::vector<std::string> describe() const { return {}; }
};

}  // namespace vksph
