// Surface tension (fluid.surface_tension, fluid.surface_tension_model): the passes of the continuum
// surface force and its coefficient. Its passes and array exist only when sigma > 0 with the CSF model
// (the plan shows them).
#pragma once

#include <vector>

#include "engine/fields.h"
#include "engine/solver.h"

namespace vksph {

// SPEC_SURFACE_TENSION of the scene: SURFACE_TENSION_NONE, _BECKER2007 or _CSF.
uint32_t surface_tension_mode(const Model& m);

// Its row of the field table: grad c per fluid particle (sorted order), under CSF.
std::vector<FieldRow> surface_tension_fields();

// Right after compute_forces (at the positions the grid was built for): compute_colour_gradient, then
// add_surface_tension adds the force to the acceleration; nothing unless the scene uses CSF
// (Becker & Teschner's cohesion is compute_forces' own term) or fluid.adhesion > 0 with wall particles
// (then add_surface_tension alone, without CSF, adds the walls' adhesion).
void record_surface_tension(const StepEnv& e, const gpu::StepPush& p);

// F: what the force's local column sum C_i is on the rest lattice (docs/PHYSICS.md): the sum over the rows of a flat surface of the rest lattice (normal along an axis) of V0 |grad c|
// per unit area, counting the rows that are surface particles (|grad c| H >= CSF_NORMAL_MIN); the
// continuum value is 1/2 (the particles sample c's jump from 1 down to c = 1/2 at the surface).
double csf_column_sum(const Model& m);

// SimParams.surface_tension: CSF sigma; Becker & Teschner's kappa = sigma / (rho0 h^3).
double surface_tension_coefficient(const Model& m);

}  // namespace vksph
