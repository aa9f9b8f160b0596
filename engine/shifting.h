// Particle shifting (fluid.shifting): a term every solver's step can end with. Its passes and
// arrays exist only when the scene asks for it (the plan shows them).
#pragma once

#include <vector>

#include "engine/fields.h"
#include "engine/solver.h"

namespace vksph {

// Its rows of the field table: dr and dv per fluid particle, when fluid.shifting is on.
std::vector<FieldRow> shifting_fields();

// compute_shift, apply_shift at the step's final positions (the grid the step's dynamics built);
// nothing when fluid.shifting = "none".
void record_shifting(const StepEnv& e, const gpu::StepPush& p);

// Its members of the scene constants (SimParams).
template <class P>
void fill_shifting_params(P& p, const Model& m) {
  const auto& f = m.scene.fluid;
  p.shift_coefficient = f.shifting_coefficient;
  p.shift_max = f.shifting_max * m.spacing;
  p.shift_surface_threshold = f.shifting_surface_threshold * m.dimension;
  p.shift_spacing = m.spacing;
}

}  // namespace vksph
