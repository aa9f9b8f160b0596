// Density by the continuity equation (fluid.density = "continuity", WCSPH): the step's density pass
// when the scene asks for it, with its diffusion term (Molteni & Colagrossi 2009; Fourtakas et al. 2019).
#pragma once

#include <vector>

#include "engine/fields.h"
#include "engine/solver.h"

namespace vksph {

// Its row of the field table: the last step's density in this step's order, when the scene asks.
std::vector<FieldRow> continuity_fields();

// The density pass of a step, right after the grid is built: compute_density (summation, and always
// at frame 0, p.flags has FLAG_EOS_PRESSURE), or reorder_density + continuity_density (every step,
// and a resumed set-up, where dt = 0 keeps the checkpoint's density).
void record_density(const StepEnv& e, const gpu::StepPush& p);

template <class P>
void fill_continuity_params(P& p, const Model& m) {
  const auto& f = m.scene.fluid;
  p.density_diffusion = f.density_diffusion_delta * m.smoothing_length * m.speed_of_sound;
  p.density_diffusion_mode = f.density_diffusion == DensityDiffusion::fourtakas ? gpu::DENSITY_DIFFUSION_FOURTAKAS
                             : f.density_diffusion == DensityDiffusion::molteni ? gpu::DENSITY_DIFFUSION_MOLTENI
                                                                                 : gpu::DENSITY_DIFFUSION_NONE;
}

}  // namespace vksph
