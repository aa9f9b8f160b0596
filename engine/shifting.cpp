#include "engine/shifting.h"

namespace vksph {

namespace {
bool shifting_on(const FieldScope& s) { return s.model.scene.fluid.shifting != Shifting::none; }
}  // namespace

std::vector<FieldRow> shifting_fields() {
  return {
      // compute_shift: dr (w = 1 at a free surface) and dv = (dr . grad) v, in sorted order
      {.name = "shift", .elem = Elem::real4, .binding = gpu::B_SHIFT, .exists = shifting_on},
      {.name = "shift_velocity", .elem = Elem::real4, .binding = gpu::B_SHIFT_VELOCITY, .exists = shifting_on},
  };
}

void record_shifting(const StepEnv& e, const gpu::StepPush& p) {
  if (e.model.scene.fluid.shifting == Shifting::none) return;
  e.dispatch("compute_shift", p, e.fluid_count);  // dr = -D grad C (Lind 2012, Skillen 2013), dv
  e.dispatch("apply_shift", p, e.fluid_count);    // x += dr, v += dv, inside the domain
}

}  // namespace vksph
