// Validation (ctest -L validation): the hydrostatic tank at every solver's defaults, with water's
// viscosity. After settling, the pressure against rho0 g depth below the top fifth (docs/DESIGN.md
// §3.4), the largest speed, the compression, no particle lost.
#include <cmath>
#include <cstdio>

#include "tools/app/cases.h"
#include "tools/app/run.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "io/vtu.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::source_path;
using vksph::test::temp_dir;

namespace {

struct TankResult {
  RunResult run;
  cases::Hydrostatic h;
  std::string dir;
  double lost = -1;  // lost_particles of the last log.csv row
};

TankResult run_tank(const std::vector<std::string>& overrides, const std::string& name) {
  RunOptions o;
  o.scene = io::load_scene_file(source_path("tests/scenes/hydrostatic_tank_2d.toml"), overrides);
  o.out_dir = temp_dir(name);
  TankResult t;
  t.run = run_simulation(o);
  t.dir = o.out_dir;
  auto lost = io::read_csv_columns(o.out_dir + "/log.csv")["lost_particles"];
  if (!lost.empty()) t.lost = lost.back();
  t.h = cases::hydrostatic(o.out_dir, 1000.0, 9.81, 0.01, 0.0);
  std::printf("%s: mean pressure error %.2f %%, L2 %.2f %%, max |v| %.4f m/s, surface drift %.4f m, %llu steps, "
              "%.1f s wall, %.2f iterations/step\n",
              name.c_str(), 100 * t.h.mean_error, 100 * t.h.l2_error, t.h.max_speed, t.h.surface_drift,
              (unsigned long long)t.run.steps, t.run.wall_s, t.run.mean_iterations);
  return t;
}

}  // namespace

// Every solver at its defaults (issue #16 item 11), with water's viscosity (the scene: laminar, 1e-6).
// PCISPH: compression at most eta everywhere, pressure within 3 % of rho0 g depth, max |v| within
// 5 % of sqrt(g H) at t = 2 s.
TEST(Validation, HydrostaticTankPcisph) {
  TankResult t = run_tank({"simulation.solver=\"pcisph\""}, "validation_hydrostatic_pcisph");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  EXPECT_LT(t.h.mean_error, 0.03);
  EXPECT_LT(t.h.max_speed, 0.05 * std::sqrt(9.81 * 0.4));
  EXPECT_EQ(t.lost, 0);
  auto frame = io::read_vtu(t.dir + "/particles/frame_000004.vtu");
  double worst = 0;
  for (const auto& a : frame.arrays)
    if (a.name == "density")
      for (double rho : a.real) worst = std::max(worst, rho / 1000.0 - 1.0);
  EXPECT_LE(worst, 0.01 * 1.001) << "compression above eta = 1 %";
  EXPECT_GT(worst, 0.0) << "the bottom of a still tank is compressed";
}

// WCSPH: pressure within 3 % and max |v| within 5 % of sqrt(g H) at t = 2 s, the surface where it was.
TEST(Validation, HydrostaticTankWcsph) {
  TankResult t = run_tank({}, "validation_hydrostatic_wcsph");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  EXPECT_LT(t.h.mean_error, 0.03);
  EXPECT_LT(t.h.max_speed, 0.05 * std::sqrt(9.81 * 0.4));
  EXPECT_LT(std::abs(t.h.surface_drift), 0.01);
  EXPECT_EQ(t.lost, 0);
}

// DFSPH (issue #17): after settling (every frame from t = 1 s) max |v| within 1 % of sqrt(g H); at
// t = 2 s the pressure within 2 % of rho0 g depth below the top fifth and the mean compression
// max(rho/rho0 - 1, 0) at most dfsph.max_density_error (0.05 %).
TEST(Validation, HydrostaticTankDfsph) {
  TankResult t = run_tank({"simulation.solver=\"dfsph\"", "output.every=0.25"}, "validation_hydrostatic_dfsph");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  const double vbound = 0.01 * std::sqrt(9.81 * 0.4);
  for (int k = 4; k <= 8; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "/particles/frame_%06d.vtu", k);
    auto frame = io::read_vtu(t.dir + name);
    double vmax = 0, compression = 0;
    size_t n = 0;
    for (const auto& a : frame.arrays) {
      if (a.name == "velocity")
        for (size_t i = 0; i + 2 < a.real.size(); i += 3)
          vmax = std::max(vmax, std::sqrt(a.real[i] * a.real[i] + a.real[i + 1] * a.real[i + 1] + a.real[i + 2] * a.real[i + 2]));
      if (a.name == "density")
        for (double rho : a.real) compression += std::max(rho / 1000.0 - 1.0, 0.0), ++n;
    }
    std::printf("dfsph tank t = %.2f s: max |v| %.4f m/s (%.2f %% of sqrt(g H)), mean compression %.4f %%\n",
                0.25 * k, vmax, 100 * vmax / std::sqrt(9.81 * 0.4), 100 * compression / n);
    EXPECT_LE(vmax, vbound) << "t = " << 0.25 * k << " s";
    if (k == 8) EXPECT_LE(compression / n, 0.0005 * 1.001) << "mean compression above eta";
  }
  EXPECT_LT(t.h.mean_error, 0.02);
  EXPECT_EQ(t.lost, 0);
}

// Issue #18: continuity density with Fourtakas et al. 2019's diffusion keeps a tank at rest at rest:
// pressure within 3 % of rho0 g depth after 40 s. The same tank with Molteni & Colagrossi 2009's
// diffusion (the known weakness: it diffuses the hydrostatic density gradient, so the tank drifts) is
// measured and printed, not bounded. Also the shifting variant (fluid.shifting = "fickian") keeps the
// summation tank's 3 % bound (at rest D = A h |v| dt vanishes).
TEST(Validation, HydrostaticTankContinuityFourtakas40s) {
  TankResult t = run_tank({"simulation.end_time=40.0", "output.every=1.0", "fluid.artificial_alpha=0.15",
                           "fluid.density=\"continuity\"", "fluid.density_diffusion=\"fourtakas\""},
                          "validation_hydrostatic_fourtakas");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  EXPECT_LT(t.h.mean_error, 0.03);
  EXPECT_LT(t.h.max_speed, 0.05 * std::sqrt(9.81 * 0.4));
  EXPECT_EQ(t.lost, 0);
}

TEST(Validation, HydrostaticTankContinuityMolteni40sDrift) {
  TankResult t = run_tank({"simulation.end_time=40.0", "output.every=1.0", "fluid.artificial_alpha=0.15",
                           "fluid.density=\"continuity\"", "fluid.density_diffusion=\"molteni\""},
                          "validation_hydrostatic_molteni");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  std::printf("Molteni drift after 40 s: mean pressure error %.2f %%, surface drift %.4f m\n", 100 * t.h.mean_error,
              t.h.surface_drift);
  EXPECT_EQ(t.lost, 0);
}

TEST(Validation, HydrostaticTankWcsphWithShifting) {
  TankResult t = run_tank({"simulation.end_time=3.0", "fluid.artificial_alpha=0.15", "fluid.shifting=\"fickian\""},
                          "validation_hydrostatic_shifting");
  ASSERT_EQ(t.run.exit_code, 0) << t.run.message;
  EXPECT_LT(t.h.mean_error, 0.03);
  EXPECT_LT(t.h.max_speed, 0.05 * std::sqrt(9.81 * 0.4));
  EXPECT_LT(std::abs(t.h.surface_drift), 0.01);
  EXPECT_EQ(t.lost, 0);
}

// The still tank's ringing without a free surface (issue #16 item 1, #17): the same tank with its lid
// on the water (domain.max = [0.5, 0.4], the box filled), Δx 0.02, to t = 0.3 s. An incompressible
// fluid that fills a closed box cannot move; the issues' still-water speed bounds (PCISPH 5 %, DFSPH
// 1 % of sqrt(g H)) apply from the first frame, and the first fluid row (the particles below Δx) stays
// within 5 % of Δx of its height at frame 0 (Δx/2 on the square lattice; a compression of at most
// η = 1 % moves it by about 1 % of Δx; it must not sink).
// Without gravity the same run must stay at rest: the control that shows the bounds can be met.
// Measured when added (docs/PHYSICS.md): both at rest without gravity; with it the first row sinks to
// 0.0054 m (PCISPH) / 0.0057 m (DFSPH), max |v| 0.44 / 0.49 m/s (22 / 25 % of sqrt(g H)): both fail.
// With the hexagonal start (fluid.lattice = "auto"): PCISPH 0.0575 m/s (2.9 %), first row 0.0102 m
// (0.0103 m at frame 0), passes; DFSPH 0.0749 m/s (3.8 %), fails.
namespace {

struct BoxResult {
  double max_speed = 0;   // over the frames after frame 0
  double first_row = 0;   // mean height of the particles below Δx at the last frame
  double first_row0 = 0;  // the same at frame 0 (Δx/2 on the square lattice; the hexagonal one's columns alternate)
  int exit_code = -1;
  std::string message;
};

BoxResult run_full_box(const std::string& solver, double g, const std::string& name) {
  const double dx = 0.02;
  std::vector<std::string> sets = {"simulation.solver=\"" + solver + "\"", "fluid.spacing=0.02",
                                   "domain.max=[0.5, 0.4]", "simulation.end_time=0.3", "output.every=0.1"};
  if (g == 0) sets.insert(sets.end(), {"simulation.gravity=[0.0, 0.0]", "fluid.speed_of_sound=20.0"});
  else sets.push_back("simulation.gravity=[0.0, " + std::to_string(-g) + "]");
  RunOptions o;
  o.scene = io::load_scene_file(source_path("tests/scenes/hydrostatic_tank_2d.toml"), sets);
  o.out_dir = temp_dir(name);
  RunResult r = run_simulation(o);
  BoxResult b;
  b.exit_code = r.exit_code;
  b.message = r.message;
  for (int k = 0; k <= 3; ++k) {
    char file[64];
    std::snprintf(file, sizeof file, "/particles/frame_%06d.vtu", k);
    auto frame = io::read_vtu(o.out_dir + file);
    for (const auto& a : frame.arrays)
      if (a.name == "velocity" && k > 0)
        for (size_t i = 0; i + 2 < a.real.size(); i += 3)
          b.max_speed = std::max(b.max_speed, std::sqrt(a.real[i] * a.real[i] + a.real[i + 1] * a.real[i + 1]));
    if (k == 0 || k == 3) {
      double sum = 0;
      int n = 0;
      for (size_t i = 0; i < frame.count(); ++i)
        if (frame.points[3 * i + 1] < dx) sum += frame.points[3 * i + 1], ++n;
      (k == 0 ? b.first_row0 : b.first_row) = n ? sum / n : 0;
    }
  }
  std::printf("%s: exit %d, max |v| %.4f m/s (%.2f %% of sqrt(g H)), first row at %.4f m (frame 0: %.4f m)\n",
              name.c_str(), b.exit_code, b.max_speed, g > 0 ? 100 * b.max_speed / std::sqrt(g * 0.4) : 0.0,
              b.first_row, b.first_row0);
  return b;
}

void expect_box_at_rest(const std::string& solver, double fraction) {
  BoxResult rest = run_full_box(solver, 0.0, "validation_full_box_" + solver + "_g0");
  ASSERT_EQ(rest.exit_code, 0) << rest.message;
  EXPECT_LT(rest.max_speed, 1e-3) << "without gravity the filled box stays at rest";
  BoxResult b = run_full_box(solver, 9.81, "validation_full_box_" + solver);
  ASSERT_EQ(b.exit_code, 0) << b.message;
  EXPECT_LE(b.max_speed, fraction * std::sqrt(9.81 * 0.4));
  EXPECT_NEAR(b.first_row, b.first_row0, 0.05 * 0.02) << "the first fluid row sinks towards the floor";
}

}  // namespace

TEST(Validation, FullBoxAtRestPcisph) { expect_box_at_rest("pcisph", 0.05); }
TEST(Validation, FullBoxAtRestDfsph) { expect_box_at_rest("dfsph", 0.01); }
