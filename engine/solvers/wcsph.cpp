// WCSPH (Becker & Teschner 2007): pressure from the Tait equation of state, symmetric pressure
// force (Monaghan 1992), symplectic Euler, the acoustic time-step limit; with wall particles, the
// wall's own pressure field (compute_wall_pressure), so the pair terms conserve energy.
#include <algorithm>

#include "engine/continuity.h"
#include "engine/particles.h"
#include "engine/shifting.h"
#include "engine/solver.h"
#include "engine/surface_tension.h"

namespace vksph {
namespace {

class Wcsph final : public Solver {
 public:
  explicit Wcsph(const Model&) {}

  std::vector<FieldRow> fields() const override {
    auto walls = [](const FieldScope& s) { return s.boundary > 0; };
    return {
        // (phi_b, head_b, rho_h, 0) per wall particle in boundary-sorted order
        // (particles.h: boundary_rest_fluid)
        {.name = "boundary_rest_fluid", .elem = Elem::real4, .per = Per::boundary,
         .binding = gpu::B_BOUNDARY_REST_FLUID, .exists = walls},
        // sorted indices of the wall particles with phi_b > 0: the ones compute_wall_pressure visits
        {.name = "boundary_pressured", .elem = Elem::u32, .per = Per::boundary,
         .binding = gpu::B_BOUNDARY_PRESSURED, .exists = walls},
        // turning bodies: rho0 (x_b - xbar_b) at rest per boundary particle (make_boundary order),
        // turned with the body by compute_wall_pressure (head_b = g . R offset)
        {.name = "body_rest_offset", .elem = Elem::real4, .per = Per::boundary, .binding = gpu::B_BODY_REST_OFFSET,
         .exists = [](const FieldScope& s) { return s.boundary > 0 && s.model.bodies_turn; }},
    };
  }

  void prepare(const StepEnv& e, const std::vector<Vec3>& boundary, const std::vector<uint32_t>& order) override {
    if (e.boundary_count == 0) return;
    std::vector<WallRestFluid> rest_fluid = boundary_rest_fluid(e.model, boundary);
    std::vector<double> rest(4ull * e.boundary_count);
    std::vector<uint32_t> pressured;
    for (uint32_t k = 0; k < e.boundary_count; ++k) {
      const WallRestFluid& w = rest_fluid[order[k]];
      rest[4 * k] = w.phi, rest[4 * k + 1] = w.head, rest[4 * k + 2] = w.rho_h;
      if (w.phi > 0) pressured.push_back(k);
    }
    auto bytes = pack_reals(rest, e.real_bytes == 8);
    e.fields["boundary_rest_fluid"].upload(bytes.data(), bytes.size());
    if (e.model.bodies_turn) {  // moving bodies: order[k] = k
      std::vector<double> offset(4ull * e.boundary_count);
      for (uint32_t k = 0; k < e.boundary_count; ++k)
        for (int a = 0; a < 3; ++a) offset[4 * k + a] = rest_fluid[order[k]].offset[a];
      auto ob = pack_reals(offset, e.real_bytes == 8);
      e.fields["body_rest_offset"].upload(ob.data(), ob.size());
    }
    if (!pressured.empty()) e.fields["boundary_pressured"].upload(pressured.data(), pressured.size() * 4);
    pressured_ = static_cast<uint32_t>(pressured.size());
  }

  void record_dynamics(const StepEnv& e, const gpu::StepPush& p) override {
    e.build_grid();                                           // hash, sort, ranges, reorder
    if (e.boundary_count > 0) {
      gpu::StepPush w = p;                                    // the wall's own density and pressure
      w.n = e.ctx.planning() || e.model.bodies_move ? e.boundary_count : pressured_;  // moving: all, re-sorted
      e.dispatch("compute_wall_pressure", w, w.n);
    }
    record_density(e, p);                                     // rho (summation or continuity), p = EOS(rho)
    record_transport_velocity(e, p);                          // fluid.shifting = "transport_velocity": a_b
    e.dispatch("compute_forces", p, e.fluid_count);           // pressure, viscosity, tension, gravity
    record_surface_tension(e, p);                             // CSF: normals, then the force (fluid.surface_tension)
    e.record_stats(p);                                        // guard and dt statistics
  }

  void record_step(const StepEnv& e, const gpu::StepPush& p) override {
    e.dispatch("integrate", p, e.fluid_count);                // symplectic Euler, the domain
    e.record_move_bodies();                                   // moving bodies to t + dt, their grid re-sorted
    gpu::StepPush d = p;
    d.flags = 0;
    record_dynamics(e, d);
  }

 private:
  uint32_t pressured_ = 0;  // wall particles with phi_b > 0
};

}  // namespace

std::unique_ptr<Solver> make_wcsph(const Model& m) { return std::make_unique<Wcsph>(m); }

}  // namespace vksph
