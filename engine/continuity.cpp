#include "engine/continuity.h"

namespace vksph {

namespace {
bool continuity_on(const FieldScope& s) { return s.model.scene.fluid.density == DensityMode::continuity; }
}  // namespace

std::vector<FieldRow> continuity_fields() {
  return {{.name = "density_previous", .elem = Elem::real, .binding = gpu::B_DENSITY_PREVIOUS, .exists = continuity_on}};
}

void record_density(const StepEnv& e, const gpu::StepPush& p) {
  // frame 0 sums it; a resumed set-up (dt = 0) keeps the checkpoint's: p = EOS(rho), the forces
  // are the straight run's after that step
  const bool frame0 = (p.flags & gpu::FLAG_EOS_PRESSURE) && !e.resumed;
  if (e.model.scene.fluid.density == DensityMode::summation || frame0) {
    e.dispatch("compute_density", p, e.fluid_count);      // rho = sum m W, p = EOS(rho)
    return;
  }
  e.dispatch("reorder_density", p, e.fluid_count);        // last step's rho into this step's order
  e.dispatch("continuity_density", p, e.fluid_count);     // rho += dt Drho/Dt (+ diffusion), p = EOS(rho)
}

}  // namespace vksph
