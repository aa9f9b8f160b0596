// The solver registry: one row per solver (name, paper, traits, factory) is the only list of
// solvers. The scene key's allowed values, vksph check, bench, study and the docs read it; adding a
// solver is its shaders, its file in engine/solvers/ and one row in engine/solver.cpp.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "engine/scene.h"

namespace vksph {

class Solver;
struct Model;

// How the shared passes behave under a solver (their specialization constants) and what the
// rest of the engine may assume about it.
struct SolverTraits {
  bool eos_pressure = true;      // compute_density writes p = EOS(rho) every step (SPEC_EOS_PRESSURE)
  bool pressure_force = true;    // compute_forces adds the pressure force (SPEC_PRESSURE_FORCE)
  bool wall_density_own = true;  // walls stand in for their own density rho_b (SPEC_WALL_DENSITY)
  bool acoustic_dt = true;       // the time step obeys the acoustic CFL limit
  bool compressed_start = true;  // fluid.hydrostatic_start compresses columns to the EOS density
  bool pressure_before_sort = false;  // p is left in the order before the step's re-sort
  bool integrate_acceleration = true;  // integrate does v += dt a (SPEC_INTEGRATE_ACCELERATION)
};

struct SolverRow {
  const char* name;        // simulation.solver
  const char* paper;       // what it implements
  const char* summary;     // one line for the scene reference
  SolverTraits traits;
  std::unique_ptr<Solver> (*make)(const Model&);
};

// The registry (engine/solver.cpp); row 0 is the default.
std::span<const SolverRow> solver_registry();
const SolverRow& solver_row(SolverId id);
// The id of a registered name (false: no such solver); solver_id throws std::invalid_argument.
bool find_solver(std::string_view name, SolverId& id);
SolverId solver_id(std::string_view name);
const char* name_of(SolverId id);

}  // namespace vksph
