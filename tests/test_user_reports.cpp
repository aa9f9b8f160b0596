// Issue 21: what a new user trips over. A scene without fluid particles is refused; silent changes
// to the asked geometry are reported by check and run; resume keeps the output grid, extends a run
// and keeps every invocation's wall time; a replaced run, a heartbeat off a terminal, a mistyped
// subcommand, a signal during the set-up; the scripts found from a build outside the source tree.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "io/atomic_file.h"
#include "io/pvd.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/resumed_run.h"
#include "tools/app/run.h"

using namespace vksph;
using vksph::test::run_cli;
using vksph::test::source_path;
using vksph::test::temp_dir;
namespace fs = std::filesystem;

namespace {

const std::string kTiny2d = "tests/scenes/tiny_2d.toml";

size_t lines_of(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

// item 2: spacing 30 (millimetres typed as metres) makes no particle: exit 2, one line naming
// fluid.spacing, where it is and the shape; nothing written.
TEST(UserReports, SceneWithoutFluidParticlesIsBadInput) {
  std::string base = temp_dir("reports_no_fluid");
  std::string scene = base + "/mm.toml";
  io::write_file_atomic(scene, "[simulation]\ndimension = 2\nend_time = 0.1\n[fluid]\nspacing = 30\n"
                               "[[fluid.box]]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\n"
                               "[domain]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n");
  for (const std::string cmd : {"check " + scene, "run " + scene + " -o " + base + "/out"}) {
    auto r = run_cli(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.output;
    EXPECT_EQ(lines_of(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find("mm.toml:5:11: error: fluid.spacing"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("fluid.box[0]"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(base + "/out"));
  // a disc smaller than the lattice, from an override
  io::write_file_atomic(scene, "[simulation]\ndimension = 2\nend_time = 0.1\n[fluid]\nspacing = 0.01\n"
                               "[[fluid.sphere]]\ncenter = [0.1, 0.1]\nradius = 0.004\n"
                               "[domain]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n");
  auto r = run_cli("check " + scene);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("fluid.sphere[0] (radius 0.004 m) holds no lattice point"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fluid.spacing = 0.01 m makes no fluid particles"), std::string::npos) << r.output;
}

// items 3, 4: fluid inside an obstacle and a box the spacing does not divide are reported by
// check and by run, with counts, the filled extent and the volume.
TEST(UserReports, SilentGeometryChangesAreReported) {
  std::string base = temp_dir("reports_geometry");
  std::string scene = base + "/g.toml";
  // 0.3 x 0.5 at 0.03 fills 0.3 x 0.48 (10 x 16 = 160 points); the obstacle holds 3 x 3 of them
  io::write_file_atomic(scene, "[simulation]\ndimension = 2\nend_time = 0.01\n[fluid]\nspacing = 0.03\n"
                               "[[fluid.box]]\nmin = [0.0, 0.0]\nmax = [0.3, 0.5]\n"
                               "[[obstacle.box]]\nmin = [0.2, 0.0]\nmax = [0.4, 0.1]\n"
                               "[domain]\nmin = [0.0, 0.0]\nmax = [0.6, 0.6]\n[output]\nevery = 0.01\n");
  auto r = run_cli("check " + scene);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("fluid.box[0] overlaps obstacle.box[0]: 9 of its 160 lattice points"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("particles  151 fluid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fluid.box[0] (0.3 x 0.5 m) is not a whole number of spacings (0.03 m): its lattice fills "
                          "0.3 x 0.48 m"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("0.144 m² of the 0.15 m² asked (4 % less fluid)"), std::string::npos) << r.output;
  r = run_cli("run " + scene + " -o " + base + "/run");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("9 of its 160 lattice points"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a whole number of spacings"), std::string::npos) << r.output;
  // a box that fits the lattice says nothing
  r = run_cli("check " + source_path(kTiny2d));
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

// item 5: with gravity off the axes the hydrostatic start is skipped, and said so.
TEST(UserReports, TiltedGravitySaysTheHydrostaticStartIsSkipped) {
  auto r = run_cli("check " + source_path(kTiny2d) + " --set 'simulation.gravity=[-2.0, -9.81]'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: simulation.gravity is not along an axis, so fluid.hydrostatic_start is skipped"),
            std::string::npos)
      << r.output;
  r = run_cli("check " + source_path(kTiny2d) +
              " --set 'simulation.gravity=[-2.0, -9.81]' --set fluid.hydrostatic_start=false");
  EXPECT_EQ(r.output.find("hydrostatic_start is skipped"), std::string::npos) << r.output;
}

// item 14: a mistyped subcommand gets the nearest one.
TEST(UserReports, MistypedSubcommandSuggestsTheNearest) {
  auto r = run_cli("runn scenes/default.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown subcommand 'runn' (did you mean 'run'?)"), std::string::npos) << r.output;
  r = run_cli("chekc x.toml");
  EXPECT_NE(r.output.find("did you mean 'check'?"), std::string::npos) << r.output;
  r = run_cli("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("expected one of: devices, run, check"), std::string::npos) << r.output;
}

// items 9, 10: -o onto an earlier run says it replaces it; off a terminal a line per frame (at most
// one per 30 s: here the first), silenced by --quiet.
TEST(UserReports, ReplacedRunAndHeartbeatOffATerminal) {
  std::string dir = temp_dir("reports_replace") + "/run";
  const std::string run = "run " + source_path(kTiny2d) + " -o " + dir + " --set simulation.end_time=0.02";
  auto r = run_cli(run);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("replacing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame 0: t = 0 / 0.02 s"), std::string::npos) << r.output;
  r = run_cli(run);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("replacing the earlier run in " + dir), std::string::npos) << r.output;
  r = run_cli(run + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("frame 0: t ="), std::string::npos) << r.output;
}

// item 6: an interrupted and resumed run names its frames as a straight run does (the interrupt's
// extra frame is replaced on resume), and its log has the same times.
TEST(UserReports, ResumedRunKeepsFrameNumbersOnTheOutputGrid) {
  Scene scene = io::load_scene_file(source_path(kTiny2d), {"simulation.end_time=0.05", "output.checkpoint_every=0.01"});
  vksph::test::StraightAndResumed r;
  ASSERT_NO_FATAL_FAILURE(vksph::test::run_straight_and_resumed(scene, temp_dir("reports_resume_grid"), r));
  auto ea = io::PvdSeries::read_pvd(r.straight_dir + "/particles.pvd");
  auto eb = io::PvdSeries::read_pvd(r.resumed_dir + "/particles.pvd");
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].time, eb[i].time) << i;
    EXPECT_EQ(ea[i].file, eb[i].file) << i;
  }
  EXPECT_EQ(io::read_csv_columns(r.straight_dir + "/log.csv")["t"], io::read_csv_columns(r.resumed_dir + "/log.csv")["t"]);
  size_t vtus = 0;
  for (const auto& e : fs::directory_iterator(r.resumed_dir + "/particles")) vtus += e.path().extension() == ".vtu";
  EXPECT_EQ(vtus, ea.size()) << "no stray frame file";
}

// items 7, 8: a finished run is extended with --set simulation.end_time (and output.every); a key
// that changes the physics is refused by name; run.json keeps the total wall time and each share.
TEST(UserReports, FinishedRunIsExtendedAndKeepsEveryInvocationsWallTime) {
  std::string dir = temp_dir("reports_extend") + "/run";
  auto r = run_cli("run " + source_path(kTiny2d) + " -o " + dir + " --set simulation.end_time=0.02");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_cli("run --resume " + dir + " --set simulation.end_time=0.04 --set output.every=0.005");
  ASSERT_EQ(r.status, 0) << r.output;
  auto pvd = io::PvdSeries::read_pvd(dir + "/particles.pvd");
  ASSERT_EQ(pvd.size(), 3u + 4u) << "0, 0.01, 0.02, then every 0.005 to 0.04";
  EXPECT_DOUBLE_EQ(pvd.back().time, 0.04);
  EXPECT_EQ(pvd.back().file, "particles/frame_000006.vtu");
  nlohmann::json info = io::read_run_json(dir);
  EXPECT_EQ(info["status"], "completed");
  EXPECT_EQ(info["scene"]["simulation"]["end_time"], 0.04);
  ASSERT_EQ(info["invocations"].size(), 2u) << info.dump(2);
  double sum = 0;
  for (const auto& inv : info["invocations"]) sum += inv["wall_s"].get<double>();
  EXPECT_NEAR(info["wall_s"].get<double>(), sum, 1e-9);
  EXPECT_GT(info["invocations"][0]["wall_s"].get<double>(), 0);
  // physics: refused, the key named
  r = run_cli("run --resume " + dir + " --set simulation.end_time=0.06 --set fluid.viscosity=0.5");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("differs from the one in " + dir + "/run.json in fluid.viscosity"), std::string::npos)
      << r.output;
  EXPECT_EQ(io::PvdSeries::read_pvd(dir + "/particles.pvd").size(), 7u) << "nothing written";
  // and it extends again from the extended run's checkpoint
  r = run_cli("run --resume " + dir + " --set simulation.end_time=0.05 --set output.every=0.005");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(io::PvdSeries::read_pvd(dir + "/particles.pvd").size(), 9u);
  EXPECT_EQ(io::read_run_json(dir)["invocations"].size(), 3u);
}

// item 5a: SIGTERM while the scene is being set up (many wall particles) ends the process at once
// with 143 and leaves no run directory.
TEST(UserReports, SignalDuringSetUpEndsAtOnceAndWritesNothing) {
  std::string dir = temp_dir("reports_setup_signal") + "/run";
  pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    std::string scene = source_path("scenes/default.toml");
    execl(VKSPH_BINARY, VKSPH_BINARY, "run", scene.c_str(), "-o", dir.c_str(), "--set",
          "domain.max=[1.2, 1.2, 1.2]", "--set", "fluid.spacing=0.0035", "--set", "fluid.box[0].max=[0.1, 0.1, 0.1]",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_FALSE(fs::exists(dir)) << "the set-up took less than 1.5 s: the test needs a bigger scene";
  kill(pid, SIGTERM);
  auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  waitpid(pid, &st, 0);
  double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 143);
  EXPECT_LT(waited, 3.0) << "a set-up takes longer; the interrupt must not wait for it";
  EXPECT_FALSE(fs::exists(dir));
}

// item 18: a build directory outside the source tree (its CMakeCache.txt names the sources) and an
// install (cmake --install) both find tools/plot_study.py.
TEST(UserReports, StudyPlotScriptIsFoundOutOfSourceAndInstalled) {
  std::string base = fs::temp_directory_path() / ("vksph-oos-" + std::to_string(getpid()));
  fs::remove_all(base);
  fs::create_directories(base + "/build");
  fs::copy_file(VKSPH_BINARY, base + "/build/vksph");
  fs::permissions(base + "/build/vksph", fs::perms::owner_all, fs::perm_options::add);
  io::write_file_atomic(base + "/build/CMakeCache.txt",
                        "CMAKE_HOME_DIRECTORY:INTERNAL=" + std::string(VKSPH_SOURCE_DIR) + "\n");
  auto help = [](const std::string& binary) {
    std::string out;
    FILE* f = popen((binary + " study --help 2>&1").c_str(), "r");
    char buf[4096];
    size_t n;
    while (f && (n = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    if (f) pclose(f);
    return out;
  };
  std::string out = help(base + "/build/vksph");
  EXPECT_NE(out.find("plot script: " + std::string(VKSPH_SOURCE_DIR) + "/tools/plot_study.py"), std::string::npos)
      << out;
  // installed: <prefix>/bin/vksph finds <prefix>/share/vksph/tools/plot_study.py
  const std::string build_dir = fs::path(VKSPH_BINARY).parent_path().string();
  std::string cmd = "cmake --install '" + build_dir + "' --prefix '" + base + "/prefix' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f : {"bin/vksph", "share/vksph/tools/plot_study.py", "share/vksph/tools/paraview/pvrun",
                        "share/vksph/tools/paraview/render_run.py", "share/vksph/scenes/default.toml"})
    EXPECT_TRUE(fs::exists(base + "/prefix/" + f)) << f;
  out = help(base + "/prefix/bin/vksph");
  EXPECT_NE(out.find("plot script: " + base + "/prefix/share/vksph/tools/plot_study.py"), std::string::npos) << out;
  fs::remove_all(base);
}
