#include "engine/shifting.h"

#include "engine/model.h"

namespace vksph {

namespace {
bool fickian_on(const FieldScope& s) { return s.model.scene.fluid.shifting == Shifting::fickian; }
bool transport_on(const FieldScope& s) { return s.model.scene.fluid.shifting == Shifting::transport_velocity; }
}  // namespace

std::vector<FieldRow> shifting_fields() {
  return {
      // compute_shift: dr (w = 1 at a free surface) and dv = (dr . grad) v, in sorted order
      {.name = "shift", .elem = Elem::real4, .binding = gpu::B_SHIFT, .exists = fickian_on},
      {.name = "shift_velocity", .elem = Elem::real4, .binding = gpu::B_SHIFT_VELOCITY, .exists = fickian_on},
      // compute_transport_velocity: a_b in sorted order, from the step's dynamics to the next integrate
      {.name = "transport_acceleration", .elem = Elem::real4, .binding = gpu::B_TRANSPORT_ACCELERATION,
       .exists = transport_on},
  };
}

void record_shifting(const StepEnv& e, const gpu::StepPush& p) {
  if (e.model.scene.fluid.shifting != Shifting::fickian) return;
  e.dispatch("compute_shift", p, e.fluid_count);  // dr = -D grad C (Lind 2012, Skillen 2013), dv
  e.dispatch("apply_shift", p, e.fluid_count);    // x += dr, v += dv, inside the domain
  e.record_neighbour_lists();                      // the lists at the shifted positions, on the same grid
}

void record_transport_velocity(const StepEnv& e, const gpu::StepPush& p) {
  if (e.model.scene.fluid.shifting != Shifting::transport_velocity) return;
  e.dispatch("compute_transport_velocity", p, e.fluid_count);  // a_b = -(p_b / m) sum (V_i^2 + V_j^2) grad W
}

double transport_background_pressure(const Model& m) {
  const auto& f = m.scene.fluid;
  if (f.background_pressure > 0) return f.background_pressure;
  // Adami et al. 2013: p_b = p0 = rho0 c^2 / gamma with their gamma = 1, whatever the scene's EOS
  // (the Tait B = rho0 c^2 / 7 measured worse: Taylor-Green L/25 decay-rate error 78 % against 15 %)
  return f.rest_density * m.speed_of_sound * m.speed_of_sound;
}

}  // namespace vksph
