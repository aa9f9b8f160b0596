// tools/vksph and engine/run: the command line end to end, exit codes, nothing written on bad
// input, the default run, a kill -9 mid-run, resume bitwise equal, guard, reproducibility.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "io/atomic_file.h"
#include "io/pvd.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "io/vtu.h"
#include "tests/support/gpu_test.h"
#include "tests/support/resumed_run.h"
#include "tools/app/run.h"

using namespace vksph;
using vksph::test::run_cli;
using vksph::test::source_path;
using vksph::test::temp_dir;
namespace fs = std::filesystem;

namespace {

// Every frame the PVD lists opens, with the contract arrays and a constant point count.
size_t check_series(const std::string& dir) {
  auto entries = io::PvdSeries::read_pvd(dir + "/particles.pvd");
  size_t count = SIZE_MAX;
  double last_t = -1;
  for (const auto& e : entries) {
    io::Frame f = io::read_vtu(dir + "/" + e.file);
    if (count == SIZE_MAX) count = f.count();
    EXPECT_EQ(f.count(), count) << e.file;
    EXPECT_GT(e.time, last_t) << "times increase";
    last_t = e.time;
    for (const char* name : {"id", "velocity", "density", "pressure"}) EXPECT_NO_THROW(vksph::test::point_array(f, name)) << name;
    for (double x : f.points) EXPECT_TRUE(std::isfinite(x));
  }
  return entries.size();
}

const std::string kTiny2d = "tests/scenes/tiny_2d.toml";

// Starts `vksph run` of the 2D dam break for 5 simulated seconds into dir, output quiet.
pid_t spawn_long_run(const std::string& dir, const std::string& every) {
  pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    std::string scene = source_path("scenes/dam_break_2d.toml"), out = "output.every=" + every;
    execl(VKSPH_BINARY, VKSPH_BINARY, "run", scene.c_str(), "-o", dir.c_str(), "--set", "simulation.end_time=5",
          "--set", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

}  // namespace

TEST(Cli, DevicesListsTheVulkanDevices) {
  auto r = run_cli("devices");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("float64"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(vksph::test::gpu_context().info().name), std::string::npos) << r.output;
}

TEST(Cli, HelpForEverySubcommand) {
  for (const char* sub : {"run", "check", "devices"}) {
    auto r = run_cli(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << r.output;
  }
}

TEST(Cli, DefaultRunWithoutAScene) {
  std::string cwd = temp_dir("cli_default");
  auto r = run_cli("run --set simulation.end_time=0.04", cwd);
  ASSERT_EQ(r.status, 0) << r.output;
  std::string dir = cwd + "/vksph-out";
  EXPECT_EQ(check_series(dir), 3u) << "frames at 0, 0.02, 0.04";
  auto info = io::read_run_json(dir);
  EXPECT_EQ(info["status"], "completed");
  for (const char* k : {"scene", "scene_hash", "version", "device", "driver", "precision", "wall_s", "steps", "pass_ms"})
    EXPECT_TRUE(info.contains(k)) << k;
  EXPECT_GT(info["pass_ms"]["compute_forces"].get<double>(), 0.0);
  std::ifstream log(dir + "/log.csv");
  std::string header;
  std::getline(log, header);
  // the contract columns (docs/DESIGN.md §3.2) first, in order; extensions after them
  EXPECT_EQ(header.rfind("t,dt,dt_limit,steps,max_speed,density_error_max,density_error_mean,iterations,"
                         "kinetic_energy,potential_energy,lost_particles,wall_s,", 0), 0u) << header;
  EXPECT_NE(header.find(",solver_density_error,mean_iterations"), std::string::npos) << header;
  EXPECT_NE(r.output.find("particles.pvd"), std::string::npos) << "says where the series is: " << r.output;
  EXPECT_TRUE(fs::exists(dir + "/checkpoint"));
}

TEST(Cli, EveryExampleSceneChecks) {
  for (const auto& e : fs::directory_iterator(source_path("scenes"))) {
    if (e.path().extension() != ".toml") continue;
    auto r = run_cli("check " + e.path().string());
    EXPECT_EQ(r.status, 0) << e.path() << ": " << r.output;
    EXPECT_NE(r.output.find("step passes"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("B per fluid particle"), std::string::npos) << r.output;
    // every [[body]] listed, by number and name, with its motion
    Scene s = io::load_scene_file(e.path().string());
    for (size_t k = 0; k < s.bodies.size(); ++k) {
      char head[32];
      std::snprintf(head, sizeof head, "body %-5zu ", k + 1);
      const std::string line = std::string(head) + s.bodies[k].name + ": ";
      EXPECT_NE(r.output.find(line), std::string::npos) << e.path() << " lists " << line << ": " << r.output;
    }
  }
}

TEST(Cli, PlanHasOnlyThePassesTheSceneNeeds) {
  auto r = run_cli("check " + source_path(kTiny2d) + " --set fluid.viscosity=0 --set fluid.artificial_alpha=0");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("none (no viscosity pass)"), std::string::npos) << r.output;
  r = run_cli("check " + source_path(kTiny2d) + " --set 'domain.boundary=\"reflect\"'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("boundary hash_particles"), std::string::npos) << "no boundary passes in reflect mode";
  EXPECT_NE(r.output.find("0 boundary"), std::string::npos) << r.output;
  r = run_cli("check " + source_path(kTiny2d) + " --set 'output.fields=[\"neighbours\"]'");
  EXPECT_NE(r.output.find("neighbour_count"), std::string::npos) << "the neighbours field adds its buffer";
}

TEST(Cli, BadInputExitsTwoAndWritesNothing) {
  std::string base = temp_dir("cli_bad");
  std::string bad_scene = base + "/bad.toml";
  io::write_file_atomic(bad_scene, "[simulation]\ndimension = 2\nend_time = 1.0\n[fluid]\nspacing = -0.01\n");
  std::string foreign = base + "/foreign";
  fs::create_directories(foreign);
  io::write_file_atomic(foreign + "/notes.txt", "mine");
  struct Case {
    std::string args, wording;
  } cases[] = {
      {"run " + bad_scene + " -o " + base + "/out1", "bad.toml:5:11: error: fluid.spacing must be > 0"},
      {"run " + source_path(kTiny2d) + " -o " + base + "/out2 --device no-such-gpu", "no-such-gpu"},
      {"run " + source_path(kTiny2d) + " -o " + base + "/out3 --set fluid.spacng=0.1", "did you mean fluid.spacing"},
      {"run " + source_path(kTiny2d) + " -o " + foreign, "not a vksph run"},
      {"run --no-such-flag -o " + base + "/out4", "no-such-flag"},
      {"run " + base + "/missing.toml -o " + base + "/out5", "missing.toml"},
      {"check " + bad_scene, "fluid.spacing must be > 0"},
      {"check " + source_path(kTiny2d) + " --set fluid.spacing=1e-5", "particles would fit"},
      {"run " + source_path(kTiny2d) + " -o " + base + "/out6 --set fluid.spacing=1e-5",
       "particles would fit"},
  };
  for (const auto& c : cases) {
    auto r = run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.wording), std::string::npos) << c.args << "\n" << r.output;
  }
  for (const char* d : {"out1", "out2", "out3", "out4", "out5", "out6"}) EXPECT_FALSE(fs::exists(base + "/" + d)) << d;
  EXPECT_EQ(std::distance(fs::directory_iterator(foreign), fs::directory_iterator{}), 1) << "foreign dir untouched";
}

// The VKSPH_* overrides are read by the CLI alone; a bad value is exit 2, one line, nothing written
// (VKSPH_WORKGROUP_SIZE=0 used to divide by zero in the dispatcher).
TEST(Cli, BadEnvironmentValueExitsTwoWithOneLine) {
  std::string base = temp_dir("cli_bad_env");
  std::string scene = source_path("tests/scenes/tiny_2d.toml");
  struct Case {
    const char *name, *value, *command;
  } cases[] = {{"VKSPH_WORKGROUP_SIZE", "0", "run"},   {"VKSPH_WORKGROUP_SIZE", "-64", "run"},
               {"VKSPH_WORKGROUP_SIZE", "abc", "run"}, {"VKSPH_WORKGROUP_SIZE", "100", "check"},
               {"VKSPH_WORKGROUP_SIZE", "", "check"},  {"VKSPH_BITONIC_FUSED", "4", "run"}};
  for (const auto& c : cases) {
    setenv(c.name, c.value, 1);
    auto r = run_cli(std::string(c.command) + " " + scene + (std::string(c.command) == "run" ? " -o " + base + "/out" : ""));
    unsetenv(c.name);
    std::string what = std::string(c.name) + "=" + c.value;
    EXPECT_EQ(r.status, 2) << what << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << what << ": " << r.output;
    EXPECT_EQ(r.output.rfind("error: " + what + ": ", 0), 0u) << r.output;
    EXPECT_FALSE(fs::exists(base + "/out")) << what;
  }
  setenv("VKSPH_WORKGROUP_SIZE", "64", 1);
  auto ok = run_cli("check " + scene);
  unsetenv("VKSPH_WORKGROUP_SIZE");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

TEST(Cli, EarlierRunIsReplaced) {
  std::string dir = temp_dir("cli_replace") + "/run";
  auto r = run_cli("run " + source_path(kTiny2d) + " -o " + dir + " --set simulation.end_time=0.04");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("run " + source_path(kTiny2d) + " -o " + dir + " --set simulation.end_time=0.02");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(check_series(dir), 3u) << "the second run's frames 0, 0.01, 0.02 only";
}

TEST(Cli, KilledMidRunLeavesASeriesThatOpens) {
  std::string dir = temp_dir("cli_kill") + "/run";
  pid_t pid = spawn_long_run(dir, "0.002");
  ASSERT_GE(pid, 0);
  auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    if (fs::exists(dir + "/particles/frame_000003.vtu")) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_GE(check_series(dir), 3u);
  // A kill during a write can leave write_file_atomic's hidden temporary (.NAME.tmp.XXXXXX) beside
  // the complete file it was replacing; nothing reads it and the next run in the directory removes it.
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (name.find(".tmp") == std::string::npos) continue;
    EXPECT_EQ(name[0], '.') << name;
    EXPECT_NE(name.find(".tmp."), std::string::npos) << name;
  }
}

TEST(Cli, InterruptedBySigintWritesAFrameAndACheckpoint) {
  std::string dir = temp_dir("cli_sigint") + "/run";
  pid_t pid = spawn_long_run(dir, "0.01");
  ASSERT_GE(pid, 0);
  auto start = std::chrono::steady_clock::now();
  // frames 0, 1 and 2 written: the frame at the interrupt is then at least the third (it is frame 2
  // itself when the signal lands before the next step)
  while (!fs::exists(dir + "/particles/frame_000002.vtu") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(240))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  EXPECT_EQ(io::read_run_json(dir)["status"], "interrupted");
  EXPECT_GE(check_series(dir), 3u);
  EXPECT_FALSE(fs::is_empty(dir + "/checkpoint"));
}

TEST(Run, ResumeIsBitwiseEqualToAStraightRunAndRefusesAnotherScene) {
  Scene scene = io::load_scene_file(source_path(kTiny2d), {"simulation.end_time=0.06", "output.checkpoint_every=0.01"});
  vksph::test::StraightAndResumed run;
  ASSERT_NO_FATAL_FAILURE(vksph::test::run_straight_and_resumed(scene, temp_dir("run_resume"), run));
  ASSERT_GT(run.straight.steps, 40u);
  EXPECT_EQ(run.resumed.steps, run.straight.steps);

  auto last_a = io::PvdSeries::read_pvd(run.straight_dir + "/particles.pvd").back();
  auto last_b = io::PvdSeries::read_pvd(run.resumed_dir + "/particles.pvd").back();
  EXPECT_EQ(last_a.time, last_b.time);
  io::Frame fa = io::read_vtu(run.straight_dir + "/" + last_a.file), fb = io::read_vtu(run.resumed_dir + "/" + last_b.file);
  ASSERT_EQ(fa.points.size(), fb.points.size());
  EXPECT_TRUE(fa.points == fb.points) << "positions bitwise equal after resume";
  EXPECT_TRUE(vksph::test::point_array(fa, "velocity").real == vksph::test::point_array(fb, "velocity").real);
  EXPECT_TRUE(vksph::test::point_array(fa, "pressure").real == vksph::test::point_array(fb, "pressure").real);
  // every regular output time survives the interruption (the stop adds its own frame between them)
  auto times = [](const std::string& pvd) {
    std::vector<double> t;
    for (const auto& e : io::PvdSeries::read_pvd(pvd)) t.push_back(e.time);
    return t;
  };
  std::vector<double> ta = times(run.straight_dir + "/particles.pvd"), tb = times(run.resumed_dir + "/particles.pvd");
  for (double t : ta) EXPECT_NE(std::find(tb.begin(), tb.end(), t), tb.end()) << "output time " << t << " lost";
  EXPECT_LE(tb.size(), ta.size() + 1);

  auto r = run_cli("run " + source_path("scenes/hydrostatic_tank_2d.toml") + " --resume " + run.resumed_dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("differs"), std::string::npos) << r.output;
}

TEST(Run, TwoRunsAreBitwiseIdentical) {
  Scene scene = io::load_scene_file(source_path(kTiny2d), {"simulation.end_time=0.04"});
  std::string base = temp_dir("run_repro");
  std::string files[2];
  for (int k = 0; k < 2; ++k) {
    RunOptions o;
    o.scene = scene;
    o.out_dir = base + "/r" + std::to_string(k);
    ASSERT_EQ(run_simulation(o).exit_code, 0);
    files[k] = io::read_file(o.out_dir + "/" + io::PvdSeries::read_pvd(o.out_dir + "/particles.pvd").back().file);
  }
  EXPECT_EQ(files[0], files[1]);
}

TEST(Run, UnstableRunStopsWithStepParticleAndPassAndKeepsItsFrames) {
  // A fixed step far above the acoustic limit blows the run up.
  Scene scene = io::load_scene_file(source_path(kTiny2d), {"simulation.end_time=1.0", "time_step.mode=\"fixed\"",
                                                          "time_step.dt=0.004", "output.every=0.004"});
  RunOptions o;
  o.scene = scene;
  o.out_dir = temp_dir("run_unstable") + "/run";
  RunResult r = run_simulation(o);
  EXPECT_EQ(r.exit_code, 1) << r.message;
  EXPECT_NE(r.message.find("step "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("in pass "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("t = "), std::string::npos) << r.message;
  EXPECT_EQ(io::read_run_json(o.out_dir)["status"].get<std::string>().rfind("failed", 0), 0u);
  EXPECT_GE(check_series(o.out_dir), 2u);
}
