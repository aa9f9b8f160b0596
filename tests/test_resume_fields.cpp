// A resume is bitwise equal to a straight run for state that positions and velocities do not
// determine: the continuity density (fluid.density = "continuity", both diffusion terms) and DFSPH's
// warm start (the last step's kappa). Before the field table's checkpointed rows the checkpoint held
// positions, velocities and ids alone; these runs then drifted from the straight ones at the first
// step after the resume. Also: a checkpoint without them (an older vksph) is said, not hidden.
#include <filesystem>

#include "engine/model.h"
#include "engine/simulation.h"
#include "io/atomic_file.h"
#include "io/pvd.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/resumed_run.h"
#include "tools/app/run.h"

using namespace vksph;
using vksph::test::source_path;
using vksph::test::temp_dir;
namespace fs = std::filesystem;

namespace {

struct Case {
  const char* name;
  std::vector<std::string> keys;
};

// Straight to end_time, then the same run stopped half way (between output times) and resumed.
void expect_resume_is_bitwise(const Case& c) {
  std::vector<std::string> keys = {"simulation.end_time=0.04", "output.every=0.01", "output.checkpoint_every=0.01"};
  keys.insert(keys.end(), c.keys.begin(), c.keys.end());
  Scene scene = io::load_scene_file(source_path("tests/scenes/tiny_2d.toml"), keys);
  test::StraightAndResumed r;
  ASSERT_NO_FATAL_FAILURE(test::run_straight_and_resumed(scene, temp_dir(std::string("resume_fields_") + c.name), r))
      << c.name;
  const std::string straight = r.straight_dir, resumed = r.resumed_dir;

  auto ea = io::PvdSeries::read_pvd(straight + "/particles.pvd");
  auto eb = io::PvdSeries::read_pvd(resumed + "/particles.pvd");
  ASSERT_EQ(ea.size(), eb.size()) << c.name;
  for (size_t i = 0; i < ea.size(); ++i)
    EXPECT_EQ(io::read_file(straight + "/" + ea[i].file), io::read_file(resumed + "/" + eb[i].file))
        << c.name << ": " << ea[i].file << " differs";
  // log.csv row for row, the wall-clock columns aside
  std::vector<std::string> wall;
  const std::string log = io::read_file(straight + "/log.csv");
  for (const auto& column : test::split_csv_line(log.substr(0, log.find('\n'))))
    if (column.find("wall") != std::string::npos) wall.push_back(column);
  EXPECT_EQ(test::read_csv_rows(straight + "/log.csv", wall), test::read_csv_rows(resumed + "/log.csv", wall))
      << c.name << ": log.csv";
}

}  // namespace

TEST(ResumeFields, ContinuityDensityResumesBitwise) {
  for (const Case& c : {Case{"molteni", {"fluid.density=continuity", "fluid.density_diffusion=molteni"}},
                        Case{"fourtakas", {"fluid.density=continuity", "fluid.density_diffusion=fourtakas"}},
                        Case{"continuity_f64", {"fluid.density=continuity", "simulation.precision=float64"}}})
    expect_resume_is_bitwise(c);
}

TEST(ResumeFields, DfsphWarmStartResumesBitwise) {
  for (const Case& c : {Case{"dfsph", {"simulation.solver=dfsph"}},
                        Case{"dfsph_cold", {"simulation.solver=dfsph", "dfsph.warm_start=false"}}})
    expect_resume_is_bitwise(c);
}

// Only the runs whose state needs them keep the arrays; a checkpoint without them restores none
// (all or nothing), says which, and the run still goes on from positions and velocities.
class ResumeFieldsGpu : public test::GpuTest {};

TEST_F(ResumeFieldsGpu, CheckpointKeepsOnlyWhatTheSceneEvolvesAndSaysWhatIsMissing) {
  struct Expect {
    std::vector<std::string> keys, fields;
  } expects[] = {{{}, {}},
                 {{"fluid.density=continuity"}, {"density"}},
                 {{"simulation.solver=pcisph"}, {}},
                 {{"simulation.solver=dfsph"}, {"dfsph_kappa_sum"}},
                 {{"simulation.solver=dfsph", "dfsph.warm_start=false"}, {}}};
  for (const auto& e : expects) {
    Scene scene = io::load_scene_file(source_path("tests/scenes/tiny_2d.toml"), e.keys);
    Model model = make_model(scene);
    Simulation sim(ctx(), model);
    sim.initialize();
    sim.step(1e-4);
    auto fields = sim.checkpointed_fields();
    std::vector<std::string> names;
    for (const auto& [name, bytes] : fields) {
      names.push_back(name);
      EXPECT_EQ(bytes.size() % sim.fluid_count(), 0u) << name;
      EXPECT_GT(bytes.size(), 0u) << name;
    }
    EXPECT_EQ(names, e.fields);
    auto missing = sim.restore_raw_state(sim.raw_state("position"), sim.raw_state("velocity"), sim.raw_state("id"));
    EXPECT_EQ(missing, e.fields);
    if (!e.fields.empty()) {
      fields.begin()->second.pop_back();
      EXPECT_THROW(sim.restore_raw_state(sim.raw_state("position"), sim.raw_state("velocity"), sim.raw_state("id"), fields),
                   std::runtime_error);
    }
  }
}
