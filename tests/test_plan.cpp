// The plan `vksph check` prints is a dry run of the code that records a step: for every example
// and test scene and its solver / grid sort / precision / boundary variants, the plan's passes equal
// the labels of the dispatches a real setup and step recorded, and its buffers equal what the
// device context saw allocated.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/model.h"
#include "engine/simulation.h"
#include "engine/solver.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"

namespace vksph {
namespace {

using test::GpuTest;

std::vector<std::string> scene_files() {
  std::vector<std::string> out;
  for (const char* dir : {"scenes", "tests/scenes"})
    for (const auto& e : std::filesystem::directory_iterator(test::source_path(dir)))
      if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string name(const std::string& path) { return std::filesystem::path(path).stem().string(); }

// Every solver of the registry, and one flip of each other axis of the plan.
std::vector<std::vector<std::string>> variants_of(const Scene& base) {
  std::vector<std::vector<std::string>> v{{}};
  for (const auto& r : solver_registry())
    if (r.name != std::string(name_of(base.simulation.solver)))
      v.push_back({std::string("simulation.solver=\"") + r.name + "\""});
  v.push_back({base.simulation.grid_sort == GridSort::counting ? "simulation.grid_sort=\"bitonic\""
                                                                : "simulation.grid_sort=\"counting\""});
  v.push_back({base.simulation.precision == Precision::float64 ? "simulation.precision=\"float32\""
                                                                : "simulation.precision=\"float64\""});
  v.push_back({base.domain.boundary == BoundaryMode::reflect ? "domain.boundary=\"particles\""
                                                             : "domain.boundary=\"reflect\""});
  // optional terms: the neighbours output field, each viscosity model, surface tension
  v.push_back({"output.fields=[\"neighbours\",\"acceleration\",\"density_error\",\"active\"]"});
  v.push_back({"fluid.viscosity_model=\"artificial\"", "fluid.artificial_alpha=0.1"});
  v.push_back({"fluid.viscosity_model=\"muller2003\"", "fluid.viscosity=1e-3"});
  v.push_back({"fluid.surface_tension=0.07"});
  v.push_back({"fluid.surface_tension=0.07", "fluid.surface_tension_model=\"becker2007\""});
  v.push_back({"fluid.shifting=\"fickian\""});
  v.push_back({"fluid.shifting=\"transport_velocity\""});  // confined scenes only (others refuse it)
  v.push_back({"fluid.density=\"continuity\"", "fluid.density_diffusion=\"fourtakas\""});
  v.push_back({"fluid.artificial_pressure=0.2"});  // WCSPH scenes only (the others refuse it)
  v.push_back({"fluid.adhesion=0.3"});
  return v;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " | ";
  return s;
}

// Checks one scene with overrides; false when the scene refuses them (bad input, not a plan).
bool check_plan_equals_recording(gpu::Context& ctx, const std::string& file, std::vector<std::string> sets,
                                 int& checked) {
  Scene s;
  Model m;
  try {
    s = io::load_scene_file(file, sets);
    m = make_model(s);
  } catch (const std::exception&) {
    return false;
  }
  const std::string what = name(file) + " " + joined(sets);
  const size_t before = ctx.allocations().size();
  Simulation sim(ctx, m);
  auto all = ctx.allocations();
  std::vector<gpu::Allocation> mine(all.begin() + long(before), all.end());
  sim.initialize();
  double dt = sim.next_dt().dt;
  sim.step(dt);
  sim.step(dt);  // a second step: the PCISPH loop's pressures come from a step, not from frame 0
  const Plan& plan = sim.plan();
  EXPECT_EQ(plan.setup_passes, sim.recorded_setup_passes()) << what;
  EXPECT_EQ(plan.step_passes, sim.recorded_step_passes()) << what;
  EXPECT_EQ(plan.buffers.size(), mine.size()) << what;
  for (size_t i = 0; i < std::min(plan.buffers.size(), mine.size()); ++i) {
    EXPECT_EQ(plan.buffers[i].name, mine[i].name) << what;
    EXPECT_EQ(plan.buffers[i].bytes, mine[i].bytes) << what << plan.buffers[i].name;
    EXPECT_EQ(plan.buffers[i].per_particle, mine[i].sizing == gpu::Sizing::per_particle) << what;
  }
  EXPECT_FALSE(plan.step_passes.empty()) << what;
  ++checked;
  return true;
}

TEST_F(GpuTest, PlanEqualsTheRecordedStepForEveryScene) {
  int checked = 0, refused = 0;
  for (const auto& file : scene_files()) {
    Scene base = io::load_scene_file(file, {"simulation.end_time=0"});
    for (auto sets : variants_of(base))
      if (!check_plan_equals_recording(ctx(), file, sets, checked)) ++refused;
  }
  EXPECT_GE(checked, 80);
  std::printf("plan = recording for %d scene variants (%d refused by the scene)\n", checked, refused);
}

// Every combination of solver x grid sort x precision x boundary on the 2D and 3D test scenes.
TEST_F(GpuTest, PlanEqualsTheRecordedStepForEveryCombination) {
  int checked = 0;
  for (const char* scene : {"tests/scenes/tiny_2d.toml", "tests/scenes/tiny_3d.toml"})
    for (const auto& solver : solver_registry())
      for (const char* sort : {"bitonic", "counting"})
        for (const char* precision : {"float32", "float64"})
          for (const char* boundary : {"particles", "reflect"}) {
            std::vector<std::string> sets = {std::string("simulation.solver=\"") + solver.name + "\"",
                                             std::string("simulation.grid_sort=\"") + sort + "\"",
                                             std::string("simulation.precision=\"") + precision + "\"",
                                             std::string("domain.boundary=\"") + boundary + "\""};
            EXPECT_TRUE(check_plan_equals_recording(ctx(), test::source_path(scene), sets, checked))
                << joined(sets);
          }
  EXPECT_EQ(checked, int(2 * solver_registry().size() * 8));
}

// The compaction the plan prints: runs as "xN", a loop as its first iteration in brackets.
TEST(PlanLog, CompactsRunsAndLoops) {
  std::vector<std::string> log = {"a", "b", "b", "b", "loop L x1..9", "p", "q", "q", "iteration", "p", "q", "q",
                                  "end loop", "c"};
  EXPECT_EQ(compact_pass_log(log), (std::vector<std::string>{"a", "b x3", "L x1..9 [p, q x2]", "c"}));
  log[9] = "z";
  EXPECT_EQ(compact_pass_log(log)[2], "L x1..9 [p, q x2] (iterations differ)");
}

}  // namespace
}  // namespace vksph
