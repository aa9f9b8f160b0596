// PCISPH (Solenthaler & Pajarola 2009, Alg. 1): from p = 0, predict positions with the current
// pressure force, correct p by delta times the predicted density error, until the error is at
// most eta; the non-pressure forces come from compute_forces, the walls stand in for rho0.
#include "engine/solvers/pcisph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/solver.h"
#include "engine/surface_tension.h"

namespace vksph {

double pcisph_delta(const Model& m) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  double g2 = 0.0;
  if (m.hexagonal) {  // the hexagonal prototype (fluid.lattice)
    for (const Vec3& r : lattice_offsets(m)) {
      double len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
      if (len > 0) g2 += std::pow(kernel_dw(s.simulation.kernel, m.kernel, len), 2);
    }
  } else {
    const int n = static_cast<int>(std::ceil(s.fluid.support)) + 1;
    for (int k = (d == 3 ? -n : 0); k <= (d == 3 ? n : 0); ++k)
      for (int j = -n; j <= n; ++j)
        for (int i = -n; i <= n; ++i) {
          double r = m.spacing * std::sqrt(double(i * i + j * j + k * k));
          if (r <= 0 || r >= m.support) continue;
          double dw = kernel_dw(s.simulation.kernel, m.kernel, r);
          g2 += dw * dw;
        }
  }
  const double v = m.mass / s.fluid.rest_density;
  return 1.0 / (2.0 * v * v * g2);
}

namespace {

class Pcisph final : public Solver {
 public:
  explicit Pcisph(const Model& m)
      : settings_(m.scene.pcisph), delta_(pcisph_delta(m)),
        walls_(m.boundary_particles && m.scene.pcisph.wall_constraint) {}

  std::vector<FieldRow> fields() const override {
    auto wall_constraint = [](const FieldScope& s) {
      return s.boundary > 0 && s.model.boundary_particles && s.model.scene.pcisph.wall_constraint;
    };
    auto no_wall_constraint = [](const FieldScope& s) {
      return !(s.boundary > 0 && s.model.boundary_particles && s.model.scene.pcisph.wall_constraint);
    };
    return {
        // x* = x + dt v*, w = active
        {.name = "predicted_position", .elem = Elem::real4, .binding = gpu::B_PREDICTED_POSITION},
        // the loop's pressure acceleration; after pcisph_total_acceleration the step's total
        {.name = "pressure_accel", .elem = Elem::real4, .binding = gpu::B_PRESSURE_ACCEL},
        {.name = "pcisph_state", .per = Per::fixed, .binding = gpu::B_SOLVER_STATE,
         .fixed_bytes = sizeof(gpu::LoopState)},
        // walls with a pressure of their own (boundary-sorted): the walls' share of their density,
        // (p_b, p_b / rho*_b^2), and the wall particles within the support of the domain
        {.name = "pcisph_wall_rest", .per = Per::boundary, .binding = gpu::B_PCISPH_WALL_REST, .exists = wall_constraint},
        {.name = "pcisph_wall_pressure", .elem = Elem::real2, .per = Per::boundary,
         .binding = gpu::B_PCISPH_WALL_PRESSURE, .exists = wall_constraint},
        {.name = "pcisph_wall_list", .elem = Elem::u32, .per = Per::boundary, .binding = gpu::B_WALL_LIST,
         .exists = wall_constraint},
        // without it, a 16-byte stand-in at the binding pcisph_pressure_force declares but does not
        // reach under SPEC_WALL_CONSTRAINT = 0 (a declared binding must hold a buffer)
        {.name = "pcisph_wall_pressure_unused", .per = Per::fixed, .binding = gpu::B_PCISPH_WALL_PRESSURE,
         .fixed_bytes = 16, .exists = no_wall_constraint},
    };
  }

  gpu::SpecValues spec_constants() const override {
    if (!walls_) return {};
    return {{gpu::SPEC_WALL_CONSTRAINT, 1u}};
  }

  void prepare(const StepEnv& e, const std::vector<Vec3>& boundary, const std::vector<uint32_t>& order) override {
    if (!e.fields.has("pcisph_wall_list")) return;
    wall_count_ = upload_wall_list(e, boundary, order, e.fields["pcisph_wall_list"]);
  }

  void fill_params(gpu::SimParamsF& p) const override { fill(p); }
  void fill_params(gpu::SimParamsD& p) const override { fill(p); }

  void record_setup(const StepEnv& e, const gpu::StepPush& p) override {
    e.stream.fill(e.fields["pressure_accel"], 0);             // no pressure acceleration before the first loop
    if (!e.model.bodies_move) wall_rest(e, p);                // static walls: their share once
    record_dynamics(e, p);
  }

  void record_dynamics(const StepEnv& e, const gpu::StepPush& p) override {
    e.build_grid();                                           // hash, sort, ranges, reorder
    if (e.model.bodies_move) wall_rest(e, p);                 // the walls' share moves with the bodies
    e.dispatch("compute_density", p, e.fluid_count);          // rho (p only in frame 0)
    e.dispatch("compute_forces", p, e.fluid_count);           // viscosity, tension, gravity
    record_surface_tension(e, p);                             // CSF: normals, then the force (fluid.surface_tension)
    e.record_stats(p);                                        // guard and dt statistics
    e.dispatch("pcisph_fold_acceleration", p, e.fluid_count); // the last total into the force limit
  }

  void record_step(const StepEnv& e, const gpu::StepPush& p) override {
    run_loop(e, p);                                           // Alg. 1: pressure until |rho*_err| <= eta
    e.dispatch("pcisph_total_acceleration", p, e.fluid_count);// a = a_non-pressure + a_pressure
    e.dispatch("integrate", p, e.fluid_count);                // symplectic Euler, the domain
    e.record_move_bodies();                                   // moving bodies to t + dt, their grid re-sorted
    gpu::StepPush d = p;
    d.flags = 0;
    record_dynamics(e, d);
  }

  SolverStepStats finish_step() override {
    SolverStepStats s;
    s.iterations = int(state_.iterations);
    float max_error;
    std::memcpy(&max_error, &state_.max_error_bits, 4);
    s.max_error = max_error;
    s.mean_error = state_.mean_error;
    s.error = settings_.error == ErrorNorm::mean ? s.mean_error : s.max_error;
    s.failed = s.error > settings_.max_density_error;
    return s;
  }

  int max_failed_steps() const override { return settings_.max_failed_steps; }
  const char* failing_pass() const override { return "pcisph_correct_pressure"; }
  std::string failure(int consecutive) const override {
    return "the PCISPH loop ended above pcisph.max_density_error " + solver_number(settings_.max_density_error) + " for " +
           std::to_string(consecutive) + " consecutive steps (pcisph.max_failed_steps) at " +
           std::to_string(settings_.max_iterations) + " iterations";
  }
  std::string warning(const SolverStepStats& s) const override {
    return "the PCISPH loop reached pcisph.max_iterations = " + std::to_string(settings_.max_iterations) +
           " with density error " + solver_number(s.error) + " above pcisph.max_density_error " +
           solver_number(settings_.max_density_error);
  }
  std::vector<std::string> describe() const override {
    char b[320];
    std::snprintf(b, sizeof b,
                  "pcisph     delta = %.6g / dt^2 Pa (prototype lattice, Solenthaler & Pajarola 2009 eq. 8), "
                  "eta %g (%s), %d..%d iterations; no acoustic dt limit",
                  delta_, settings_.max_density_error, settings_.error == ErrorNorm::mean ? "mean" : "max",
                  settings_.min_iterations, settings_.max_iterations);
    return {b};
  }

 private:
  template <class P> void fill(P& p) const {
    p.pcisph_delta = delta_;
    p.pcisph_eta = settings_.max_density_error;
    p.pcisph_min_iterations = uint32_t(std::max(settings_.min_iterations, 1));
    p.pcisph_max_iterations = uint32_t(std::max(settings_.max_iterations, settings_.min_iterations));
    p.pcisph_error_mean = settings_.error == ErrorNorm::mean ? 1u : 0u;
  }

  // On the positions of time t, from p = 0: {predict x*, v* -> predicted density and pressure update
  // -> pressure acceleration -> exit test}, min_iterations + 1 first, then in batches.
  void run_loop(const StepEnv& e, const gpu::StepPush& p) {
    const uint32_t max_it = uint32_t(std::max(settings_.max_iterations, settings_.min_iterations));
    e.stream.fill(e.fields["pressure"], 0);
    e.stream.fill(e.fields["pressure_accel"], 0);
    e.stream.fill(e.fields["pcisph_state"], 0);
    const bool walls = walls_ && e.boundary_count > 0;
    if (walls) e.stream.fill(e.fields["pcisph_wall_pressure"], 0);
    gpu::StepPush w = wall_push(e, p);
    gpu::StepPush q{};
    q.n = e.partial_count;
    state_ = e.record_loop("pcisph loop x" + std::to_string(settings_.min_iterations) + ".." +
                               std::to_string(settings_.max_iterations),
                           max_it, uint32_t(std::max(settings_.min_iterations, 1)) + 1, e.fields["pcisph_state"], [&] {
                             e.dispatch("pcisph_predict", p, e.fluid_count);          // x*, v* with the current pressure force
                             e.dispatch("pcisph_correct_pressure", p, e.fluid_count); // p += delta (rho* - rho0)
                             if (walls) e.dispatch("pcisph_wall_pressure", w, w.n);    // p_b += delta (rho*_b - rho0)
                             e.dispatch("pcisph_pressure_force", p, e.fluid_count);   // the pressure acceleration
                             e.dispatch_groups("pcisph_finish_error", q, 1);          // the exit test, on the device
                           });
  }

  // The walls' own pressure: one invocation per wall particle within the support of the domain.
  gpu::StepPush wall_push(const StepEnv& e, const gpu::StepPush& p) const {
    gpu::StepPush w = p;
    w.n = e.ctx.planning() ? e.boundary_count : wall_count_;
    return w;
  }

  // The walls' own share of their density (pcisph_wall_rest), for the wall particles in the list.
  void wall_rest(const StepEnv& e, const gpu::StepPush& p) const {
    if (!walls_ || e.boundary_count == 0) return;
    gpu::StepPush w = wall_push(e, p);
    e.dispatch("pcisph_wall_rest", w, w.n);
  }

  Scene::Pcisph settings_;
  double delta_;
  bool walls_ = false;       // wall particles with a pressure of their own (pcisph.wall_constraint)
  uint32_t wall_count_ = 0;  // wall particles within the support of the domain
  gpu::LoopState state_{};
};

}  // namespace

std::unique_ptr<Solver> make_pcisph(const Model& m) { return std::make_unique<Pcisph>(m); }

}  // namespace vksph
