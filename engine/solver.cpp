#include "engine/solver.h"

#include "engine/particles.h"

#include <cstdio>
#include <stdexcept>

namespace vksph {

// One row per solver; each factory lives in its solver's file (engine/solvers/).
std::unique_ptr<Solver> make_wcsph(const Model& m);
std::unique_ptr<Solver> make_pcisph(const Model& m);
std::unique_ptr<Solver> make_dfsph(const Model& m);

namespace {

const SolverRow kRegistry[] = {
    {"wcsph", "Becker & Teschner 2007",
     "weakly compressible SPH: Tait equation of state, acoustic time-step limit", SolverTraits{}, make_wcsph},
    {"pcisph", "Solenthaler & Pajarola 2009",
     "predictive-corrective incompressible SPH (settings in [pcisph]; no acoustic time-step limit, the pressure "
     "comes from its loop, not from the equation of state)",
     SolverTraits{.eos_pressure = false, .pressure_force = false, .wall_density_own = false, .acoustic_dt = false,
                  .compressed_start = false, .pressure_before_sort = true},
     make_pcisph},
    {"dfsph", "Bender & Koschier 2015, 2017",
     "divergence-free SPH: a constant-density and a divergence-free solver on the velocities (settings in "
     "[dfsph]; steps at the velocity CFL limit, no acoustic limit)",
     SolverTraits{.eos_pressure = false, .pressure_force = false, .wall_density_own = false, .acoustic_dt = false,
                  .compressed_start = false, .pressure_before_sort = true, .integrate_acceleration = false},
     make_dfsph},
};

}  // namespace

std::span<const SolverRow> solver_registry() { return kRegistry; }

const SolverRow& solver_row(SolverId id) {
  auto i = static_cast<size_t>(id);
  if (i >= std::size(kRegistry)) throw std::logic_error("no solver with id " + std::to_string(i));
  return kRegistry[i];
}

bool find_solver(std::string_view name, SolverId& id) {
  for (size_t i = 0; i < std::size(kRegistry); ++i)
    if (name == kRegistry[i].name) {
      id = static_cast<SolverId>(i);
      return true;
    }
  return false;
}

SolverId solver_id(std::string_view name) {
  SolverId id{};
  if (!find_solver(name, id)) throw std::invalid_argument("no solver named " + std::string(name));
  return id;
}

uint32_t upload_wall_list(const StepEnv& e, const std::vector<Vec3>& boundary, const std::vector<uint32_t>& order,
                          gpu::Buffer& list) {
  std::vector<uint32_t> k = walls_within_reach(e.model, boundary, order);
  if (!k.empty()) list.upload(k.data(), k.size() * 4);
  return static_cast<uint32_t>(k.size());
}

std::string solver_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

const char* name_of(SolverId id) { return solver_row(id).name; }

void StepEnv::dispatch(std::string_view pass, const gpu::StepPush& p, uint64_t invocations) const {
  stream.dispatch(ctx.pipeline(pass, cfg.fp64, cfg.spec), fluid_set, p, invocations);
}

void StepEnv::dispatch_groups(std::string_view pass, const gpu::StepPush& p, uint32_t groups) const {
  stream.dispatch_groups(ctx.pipeline(pass, cfg.fp64, cfg.spec), fluid_set, p, groups);
}

void StepEnv::build_grid() const {
  grid.record_build(stream, fluid_set, cfg, particles, 4 * real_bytes);
  record_neighbour_lists();
}

void StepEnv::record_neighbour_lists() const {
  if (!model.neighbour_lists) return;
  gpu::StepPush p{};
  p.n = fluid_count;
  dispatch("build_neighbour_lists", p, fluid_count);  // each fluid particle's neighbours, once a step
}

void StepEnv::record_stats(const gpu::StepPush& p) const {
  dispatch("reduce_stats", p, fluid_count);
  gpu::StepPush q{};
  q.n = partial_count;
  dispatch_groups("finish_stats", q, 1);
}

gpu::LoopState StepEnv::record_loop(const std::string& label, uint32_t max_iterations, uint32_t first,
                                    const gpu::Buffer& state, const std::function<void()>& iteration) const {
  constexpr uint32_t kBatch = 4;  // iterations recorded per host check after the first batch
  gpu::LoopState st{};
  uint32_t recorded = 0, batch = first;
  stream.mark("loop " + label);
  while (true) {
    for (uint32_t k = 0; k < batch && recorded < max_iterations; ++k, ++recorded) {
      if (recorded > 0) stream.mark("iteration");
      iteration();
      if (ctx.planning()) break;
    }
    stream.submit_and_wait();
    state.download(&st, sizeof st);
    stream.begin();
    if (st.converged || recorded >= max_iterations || ctx.planning()) break;
    batch = kBatch;
  }
  stream.mark("end loop");
  return st;
}

}  // namespace vksph
