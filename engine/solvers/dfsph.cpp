// DFSPH (Bender & Koschier 2015, 2017): divergence-free SPH. Per step: v* = v + dt a^nonp; the
// constant-density solver corrects v* until the mean predicted compression is at most
// max_density_error; positions move with v*; at the new positions the grid, density and the
// factor alpha; the divergence-free solver corrects v until the mean density change rate is at
// most max_divergence_error; the non-pressure forces for the next step. Both solvers start from
// the last step's kappa (warm start). The time step follows the velocity CFL limit only.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/solvers/pcisph.h"
#include "engine/solver.h"
#include "engine/surface_tension.h"

namespace vksph {
namespace {

// alpha_0 = rho0 / sum_j |m grad W_ij|^2 over a full prototype lattice neighbourhood (F = 0 there):
// with PCISPH's delta = 1 / (2 V^2 sum |grad W|^2), alpha_0 = 2 delta / rho0.
double dfsph_alpha_max(const Model& m) { return 2.0 * pcisph_delta(m) / m.scene.fluid.rest_density; }

class Dfsph final : public Solver {
 public:
  explicit Dfsph(const Model& m)
      : settings_(m.scene.dfsph), walls_(m.boundary_particles && m.scene.dfsph.wall_constraint),
        wall_lists_(walls_ && m.neighbour_lists), capacity_(m.neighbour_capacity), alpha_max_(dfsph_alpha_max(m)) {}

  std::vector<FieldRow> fields() const override {
    auto wall_constraint = [](const FieldScope& s) {
      return s.boundary > 0 && s.model.boundary_particles && s.model.scene.dfsph.wall_constraint;
    };
    auto no_wall_constraint = [](const FieldScope& s) {
      return !(s.boundary > 0 && s.model.boundary_particles && s.model.scene.dfsph.wall_constraint);
    };
    auto wall_lists = [](const FieldScope& s) {
      return s.boundary > 0 && s.model.boundary_particles && s.model.scene.dfsph.wall_constraint && s.model.neighbour_lists;
    };
    return {
        {.name = "dfsph_factor", .elem = Elem::real, .binding = gpu::B_DFSPH_FACTOR},
        {.name = "dfsph_kappa", .elem = Elem::real, .binding = gpu::B_DFSPH_KAPPA},
        // (constant-density, divergence-free) kappa summed over a step: the warm start of the next
        {.name = "dfsph_kappa_sum", .elem = Elem::real2, .binding = gpu::B_DFSPH_KAPPA_SUM,
         .checkpointed = [](const FieldScope& s) { return s.model.scene.dfsph.warm_start; }},
        {.name = "dfsph_kappa_sum_sorted", .elem = Elem::real2, .binding = gpu::B_DFSPH_KAPPA_SUM_SORTED},
        {.name = "dfsph_state", .per = Per::fixed, .binding = gpu::B_SOLVER_STATE,
         .fixed_bytes = sizeof(gpu::LoopState)},
        // walls with a constraint of their own (boundary-sorted): (rho_b, alpha_b, 0, 0), kappa_b, and
        // the wall particles within the support of the domain
        {.name = "dfsph_wall", .elem = Elem::real4, .per = Per::boundary, .binding = gpu::B_DFSPH_WALL,
         .exists = wall_constraint},
        {.name = "dfsph_wall_kappa", .elem = Elem::real, .per = Per::boundary, .binding = gpu::B_DFSPH_WALL_KAPPA,
         .exists = wall_constraint},
        {.name = "dfsph_wall_list", .elem = Elem::u32, .per = Per::boundary, .binding = gpu::B_WALL_LIST,
         .exists = wall_constraint},
        // without it, 16-byte stand-ins at the two bindings dfsph_correct_velocity declares but does
        // not reach under SPEC_WALL_CONSTRAINT = 0 (a declared binding must hold a buffer)
        {.name = "dfsph_wall_unused", .per = Per::fixed, .binding = gpu::B_DFSPH_WALL, .fixed_bytes = 16,
         .exists = no_wall_constraint},
        {.name = "dfsph_wall_kappa_unused", .per = Per::fixed, .binding = gpu::B_DFSPH_WALL_KAPPA, .fixed_bytes = 16,
         .exists = no_wall_constraint},
        // with simulation.neighbour_lists: each listed wall particle's fluid neighbours (build_wall_neighbour_lists;
        // rows per boundary particle, of which the first wall_count_ are used); without, Simulation::bind_fluid
        // fills the bindings the wall passes declare
        {.name = "dfsph_wall_neighbours", .elem = Elem::u32, .per = Per::boundary,
         .binding = gpu::B_DFSPH_WALL_NEIGHBOURS, .exists = wall_lists, .repeat = capacity_},
        {.name = "dfsph_wall_neighbour_count", .elem = Elem::u32, .per = Per::boundary,
         .binding = gpu::B_DFSPH_WALL_NEIGHBOUR_COUNT, .exists = wall_lists, .repeat = 2},
    };
  }

  gpu::SpecValues spec_constants() const override {
    if (!walls_) return {};
    return {{gpu::SPEC_WALL_CONSTRAINT, 1u}};
  }

  void prepare(const StepEnv& e, const std::vector<Vec3>& boundary, const std::vector<uint32_t>& order) override {
    if (!e.fields.has("dfsph_wall")) return;
    wall_count_ = upload_wall_list(e, boundary, order, e.fields["dfsph_wall_list"]);
  }

  void fill_params(gpu::SimParamsF& p) const override { fill(p); }
  void fill_params(gpu::SimParamsD& p) const override { fill(p); }

  // Frame 0: density, alpha and the non-pressure forces at the initial positions (the initial
  // velocities are the scene's: no divergence-free correction before the first step).
  void record_setup(const StepEnv& e, const gpu::StepPush& p) override {
    const bool kept = e.resumed && settings_.warm_start;      // a checkpoint's warm start
    if (!kept) e.stream.fill(e.fields["dfsph_kappa_sum"], 0); // no kappa to warm-start from
    if (e.fields.has("dfsph_wall")) {                         // walls fluid cannot reach stay at 0
      e.stream.fill(e.fields["dfsph_wall"], 0);
      e.stream.fill(e.fields["dfsph_wall_kappa"], 0);
    }
    e.build_grid();                                           // hash, sort, ranges, reorder
    wall_neighbour_lists(e, p);                               // the walls' fluid neighbours (neighbour lists)
    if (kept) follow_sort(e, p);                              // the saved kappa follows the sort
    e.dispatch("compute_density", p, e.fluid_count);          // rho (and p = EOS(rho) for frame 0)
    e.dispatch("dfsph_compute_factor", p, e.fluid_count);     // alpha_i
    wall_factor(e, p, true);                                  // rho_b, alpha_b (and the walls' share)
    e.dispatch("compute_forces", p, e.fluid_count);           // viscosity, tension, gravity
    record_surface_tension(e, p);                             // CSF: normals, then the force (fluid.surface_tension)
    e.record_stats(p);                                        // guard and dt statistics
  }

  void record_dynamics(const StepEnv& e, const gpu::StepPush& p) override {
    e.build_grid();                                           // hash, sort, ranges, reorder
    wall_neighbour_lists(e, p);                               // the walls' fluid neighbours (neighbour lists)
    follow_sort(e, p);                                        // the warm start follows the sort
    e.dispatch("compute_density", p, e.fluid_count);          // rho
    e.dispatch("dfsph_compute_factor", p, e.fluid_count);     // alpha_i
    wall_factor(e, p, false);                                 // rho_b, alpha_b
    if (settings_.divergence_solver)
      divergence_ = solve(e, p, gpu::FLAG_DIVERGENCE);        // Drho/Dt -> 0 on v
    e.dispatch("compute_forces", p, e.fluid_count);           // viscosity, tension, gravity
    record_surface_tension(e, p);                             // CSF: normals, then the force (fluid.surface_tension)
    e.record_stats(p);                                        // guard and dt statistics
  }

  void record_step(const StepEnv& e, const gpu::StepPush& p) override {
    e.dispatch("dfsph_predict_velocity", p, e.fluid_count);   // v* = v + dt a^nonp
    density_ = solve(e, p, 0);                                // rho* -> rho0 on v*
    e.dispatch("integrate", p, e.fluid_count);                // x += dt v*, the domain
    e.record_move_bodies();                                   // moving bodies to t + dt, their grid re-sorted
    gpu::StepPush d = p;
    d.flags = 0;
    record_dynamics(e, d);
  }

  SolverStepStats finish_step() override {
    SolverStepStats s;
    s.iterations = int(density_.iterations);
    float max_error;
    std::memcpy(&max_error, &density_.max_error_bits, 4);
    s.max_error = max_error;
    s.mean_error = density_.mean_error;
    s.error = s.mean_error;
    s.failed = s.error > settings_.max_density_error;
    s.columns = {double(divergence_.iterations), divergence_.mean_error};
    return s;
  }
  std::vector<std::string> log_columns() const override { return {"divergence_iterations", "divergence_error"}; }

  int max_failed_steps() const override { return settings_.max_failed_steps; }
  const char* failing_pass() const override { return "dfsph_density_error"; }
  std::string failure(int consecutive) const override {
    return "the DFSPH constant-density solver ended above dfsph.max_density_error " +
           solver_number(settings_.max_density_error) + " for " + std::to_string(consecutive) +
           " consecutive steps (dfsph.max_failed_steps) at " + std::to_string(settings_.max_iterations) +
           " iterations";
  }
  std::string warning(const SolverStepStats& s) const override {
    return "the DFSPH constant-density solver reached dfsph.max_iterations = " +
           std::to_string(settings_.max_iterations) + " with mean density error " + solver_number(s.error) +
           " above dfsph.max_density_error " + solver_number(settings_.max_density_error);
  }
  std::vector<std::string> describe() const override {
    char b[320];
    std::snprintf(b, sizeof b,
                  "dfsph      density eta %g (mean), divergence eta %g (mean Drho/Dt dt)%s, %d..%d iterations, "
                  "warm start %s; no acoustic dt limit",
                  settings_.max_density_error, settings_.max_divergence_error,
                  settings_.divergence_solver ? "" : " (divergence solver off)", settings_.min_iterations,
                  settings_.max_iterations, settings_.warm_start ? "on" : "off");
    return {b};
  }

 private:
  template <class P> void fill(P& p) const {
    p.dfsph_density_eta = settings_.max_density_error;
    p.dfsph_alpha_max = alpha_max_;
    p.dfsph_divergence_eta = settings_.max_divergence_error;
    p.dfsph_min_iterations = uint32_t(std::max(settings_.min_iterations, 1));
    p.dfsph_max_iterations = uint32_t(std::max(settings_.max_iterations, settings_.min_iterations));
  }

  // The walls' own constraint: one invocation per wall particle fluid can reach.
  gpu::StepPush wall_push(const StepEnv& e, const gpu::StepPush& p) const {
    gpu::StepPush w = p;
    w.n = e.ctx.planning() ? e.boundary_count : wall_count_;
    return w;
  }
  void wall_factor(const StepEnv& e, const gpu::StepPush& p, bool setup) const {
    if (!walls_ || e.boundary_count == 0) return;
    gpu::StepPush w = wall_push(e, p);
    if (setup || e.model.bodies_move) w.flags |= gpu::FLAG_WALL_SHARE;  // the walls' share of rho_b
    e.dispatch("dfsph_wall_factor", w, w.n);
  }

  // simulation.neighbour_lists: the listed wall particles' fluid neighbours through the grid just built.
  void wall_neighbour_lists(const StepEnv& e, const gpu::StepPush& p) const {
    if (!wall_lists_ || e.boundary_count == 0) return;
    gpu::StepPush w = wall_push(e, p);
    e.dispatch("build_wall_neighbour_lists", w, w.n);
  }

  // The last step's kappa sum gathered into the order of the sort just built.
  static void follow_sort(const StepEnv& e, const gpu::StepPush& p) {
    e.dispatch("dfsph_reorder_kappa", p, e.fluid_count);
    e.stream.copy(e.fields["dfsph_kappa_sum_sorted"], e.fields["dfsph_kappa_sum"], e.fields["dfsph_kappa_sum"].size());
  }

  // One of the two solvers (Bender & Koschier 2017, Alg. 2 and 3): the warm start applies half the
  // last step's kappa sum once, then {error and kappa -> velocity correction -> exit test on the
  // error before that correction}, as the paper's loop, until the mean error is at most eta.
  gpu::LoopState solve(const StepEnv& e, const gpu::StepPush& p, uint32_t solver_flag) {
    gpu::StepPush s = p;
    s.flags = solver_flag | (settings_.warm_start ? gpu::FLAG_WARM_START : 0u);
    e.stream.fill(e.fields["dfsph_state"], 0);
    if (settings_.warm_start) {
      gpu::StepPush w = s;
      w.flags |= gpu::FLAG_APPLY_SUM;
      e.dispatch("dfsph_correct_velocity", w, e.fluid_count);  // last step's kappa, once
    }
    gpu::StepPush q = s;
    q.n = e.partial_count;
    const bool divergence = solver_flag & gpu::FLAG_DIVERGENCE;
    const char* error_pass = divergence ? "dfsph_divergence_error" : "dfsph_density_error";
    const uint32_t min_it = divergence ? 1u : uint32_t(std::max(settings_.min_iterations, 1));
    const uint32_t max_it = uint32_t(std::max(settings_.max_iterations, settings_.min_iterations));
    std::string label = std::string(divergence ? "dfsph divergence-free" : "dfsph constant-density") + " loop x" +
                        std::to_string(min_it) + ".." + std::to_string(max_it);
    return e.record_loop(label, max_it, min_it + 1, e.fields["dfsph_state"], [&] {
      e.dispatch(error_pass, s, e.fluid_count);               // kappa and the error partials
      if (walls_ && e.boundary_count > 0) {
        gpu::StepPush w = wall_push(e, s);
        e.dispatch("dfsph_wall_error", w, w.n);               // the walls' kappa_b
      }
      e.dispatch("dfsph_correct_velocity", s, e.fluid_count); // v -= dt sum (kappa_i/rho_i + kappa_j/rho_j) grad W
      e.dispatch_groups("dfsph_finish_error", q, 1);          // the exit test on this iteration's error
    });
  }

  Scene::Dfsph settings_;
  bool walls_ = false;          // wall particles with a constraint of their own (dfsph.wall_constraint)
  bool wall_lists_ = false;     // ... whose fluid neighbours are listed (simulation.neighbour_lists)
  uint32_t capacity_ = 0;       // slots per list (Model::neighbour_capacity)
  uint32_t wall_count_ = 0;     // wall particles fluid can reach
  double alpha_max_ = 0;        // alpha of a full prototype neighbourhood: the cap of alpha_i
  gpu::LoopState density_{}, divergence_{};
};

}  // namespace

std::unique_ptr<Solver> make_dfsph(const Model& m) { return std::make_unique<Dfsph>(m); }

}  // namespace vksph
