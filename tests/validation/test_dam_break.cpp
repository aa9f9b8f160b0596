// Validation (ctest -L validation, minutes on lavapipe): the 2D dam break of Martin & Moyce 1952
// (scenes/dam_break_2d.toml, n^2 = 2, a = 2.25 in) against the surge-front data, for every solver of
// the registry at L/20 and L/40, each its own test; float32 against float64; no leak.
//
// Each solver is compared with the experiment, never with another solver. Two errors over the front
// positions Z in [1.3, 3.7]: the RMS of (T_sim - T_exp) / T_exp and its mean (signed: a front that
// arrives late fails like an early one, which the RMS alone cannot tell apart). The bound is the
// physics': an instant release runs some 12 % ahead of the gated experiment (SPlisHSPlasH 12.5-13.4 %
// at L/40-L/80), so RMS <= 15 % and |signed| <= 15 %. The run itself must reach end_time: a solver
// the guard stops fails here even when the front had passed the window.
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "engine/model.h"
#include "engine/solver_registry.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tools/app/cases.h"
#include "tools/app/run.h"

using namespace vksph;
using vksph::test::source_path;
using vksph::test::temp_dir;

namespace {

constexpr double kColumn = 0.146;  // a [m]: the scene's column width
constexpr double kBound = 0.15;

const std::string& reference() {
  static const std::string ref = source_path("tests/refdata/dambreak2d_martin_moyce1952_surge_front.csv");
  return ref;
}

std::vector<std::string> solver_names() {
  std::vector<std::string> out;
  for (const auto& row : solver_registry()) out.emplace_back(row.name);
  return out;
}

struct FrontRun {
  RunResult run;
  cases::DamBreakFront front;
  bool measured = false;  // the front crossed every reference position
  std::string error;      // why not
  double lost = -1;       // lost_particles of the last log.csv row
};

FrontRun run_front(const std::string& name, std::vector<std::string> sets) {
  sets.push_back("simulation.grid_sort=\"counting\"");
  RunOptions o;
  o.scene = io::load_scene_file(source_path("scenes/dam_break_2d.toml"), sets);
  o.out_dir = temp_dir(name);
  FrontRun f;
  f.run = run_simulation(o);
  auto lost = io::read_csv_columns(o.out_dir + "/log.csv")["lost_particles"];
  if (!lost.empty()) f.lost = lost.back();
  try {
    f.front = cases::dam_break_front(o.out_dir, kColumn, 0.0, 9.81, reference());
    f.measured = true;
  } catch (const std::exception& e) {
    f.error = e.what();
  }
  for (const auto& p : f.front.points)
    std::printf("%s Z = %.3f  T_exp = %.3f  T = %.3f  (%+.2f %%)\n", name.c_str(), p.Z, p.T_ref, p.T_sim,
                100 * (p.T_sim - p.T_ref) / p.T_ref);
  std::printf("%s: exit %d (%s), RMS error in T %.2f %%, signed %+.2f %%, %llu steps, %.2f iterations/step, "
              "%.1f s wall\n", name.c_str(), f.run.exit_code, f.run.status.c_str(), 100 * f.front.rms_error,
              100 * f.front.signed_error, (unsigned long long)f.run.steps, f.run.mean_iterations, f.run.wall_s);
  return f;
}

}  // namespace

// (solver, columns across the column width: L/20 or L/40)
class DamBreak2d : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(DamBreak2d, FrontAgainstMartinMoyce) {
  const auto& [solver, n] = GetParam();
  const std::string name = "validation_dam_break_" + solver + "_l" + std::to_string(n);
  char spacing[64];
  std::snprintf(spacing, sizeof spacing, "fluid.spacing=%.17g", kColumn / n);
  FrontRun f = run_front(name, {"simulation.solver=\"" + solver + "\"", spacing});
  EXPECT_EQ(f.run.exit_code, 0) << solver << " L/" << n << " did not reach end_time: " << f.run.message;
  // the column a x 2a: n x 2n particles on the square lattice; on the hexagonal one (fluid.lattice auto,
  // PCISPH and DFSPH) the lattice points inside it, whose cells fill it to within one column and one row
  Model m = make_model(io::load_scene_file(source_path("scenes/dam_break_2d.toml"),
                                           {"simulation.solver=\"" + solver + "\"", spacing}));
  if (!m.hexagonal) EXPECT_EQ(f.run.fluid_particles, uint32_t(n * 2 * n));
  else
    EXPECT_NEAR(f.run.fluid_particles * m.hex_a * m.hex_b, 2 * kColumn * kColumn,
                m.hex_b * 2 * kColumn + m.hex_a * kColumn);
  EXPECT_EQ(f.lost, 0) << "no particle leaves the tank";
  ASSERT_TRUE(f.measured) << f.error;
  EXPECT_EQ(f.front.points.size(), 3u) << "Z = 1.474, 2.292, 2.995 of the a = 2.25 in series";
  EXPECT_LE(f.front.rms_error, kBound) << "RMS error in T against the experiment";
  EXPECT_LE(std::abs(f.front.signed_error), kBound) << "mean signed error in T (< 0: ahead, > 0: late)";
}

INSTANTIATE_TEST_SUITE_P(EverySolver, DamBreak2d,
                         ::testing::Combine(::testing::ValuesIn(solver_names()), ::testing::Values(20, 40)),
                         [](const ::testing::TestParamInfo<DamBreak2d::ParamType>& p) {
                           return std::get<0>(p.param) + "_L" + std::to_string(std::get<1>(p.param));
                         });

// float32 and float64 give the same front (the splash is chaotic, the front is not): the default
// solver at L/20, within 1 % in RMS and in the signed error.
TEST(Validation, DamBreak2dFloat32AgainstFloat64) {
  const std::string solver = solver_registry()[0].name;
  char spacing[64];
  std::snprintf(spacing, sizeof spacing, "fluid.spacing=%.17g", kColumn / 20);
  FrontRun a = run_front("validation_dam_break_f32", {"simulation.solver=\"" + solver + "\"", spacing,
                                                      "simulation.precision=\"float32\""});
  FrontRun b = run_front("validation_dam_break_f64", {"simulation.solver=\"" + solver + "\"", spacing,
                                                      "simulation.precision=\"float64\""});
  ASSERT_EQ(a.run.exit_code, 0) << a.run.message;
  ASSERT_EQ(b.run.exit_code, 0) << b.run.message;
  ASSERT_TRUE(a.measured && b.measured) << a.error << b.error;
  EXPECT_NEAR(a.front.rms_error, b.front.rms_error, 0.01);
  EXPECT_NEAR(a.front.signed_error, b.front.signed_error, 0.01);
}

// Issue #16 item 2: a dam break runs through its wall impact at default settings, in every solver.
// Koshizuka & Oka's tank (the scene's: column 0.146 x 0.292 m, tank 0.584 m long, dx 0.00365) with
// water's viscosity (laminar, 1e-6) and every other key at its default, to t = 0.4 s: the front hits
// the far wall at t ~ 0.29 s. Measured, WCSPH: the guard stopped it at t = 0.292 s (density error 21 %
// beside the bottom-right corner) while the wall's density amplified the impact by 1/phi_b (43x at
// the corner particle); with the impact's compression counted at the wall as in the fluid it reaches
// t = 0.4 s (largest density error 4.9 % at the end, none lost).
class DamBreakWallImpact : public ::testing::TestWithParam<std::string> {};

TEST_P(DamBreakWallImpact, RunsThroughTheFarWallImpact) {
  const std::string& solver = GetParam();
  RunOptions o;
  o.scene = io::load_scene_file(source_path("scenes/dam_break_2d.toml"),
                                {"simulation.solver=\"" + solver + "\"", "simulation.end_time=0.4",
                                 "fluid.viscosity_model=\"laminar\"", "fluid.viscosity=1e-6",
                                 "fluid.artificial_alpha=0.0", "output.every=0.05"});
  o.out_dir = temp_dir("validation_wall_impact_" + solver);
  RunResult r = run_simulation(o);
  auto lost = io::read_csv_columns(o.out_dir + "/log.csv")["lost_particles"];
  std::printf("wall impact %s: exit %d (%s), %llu steps, %.1f s wall\n", solver.c_str(), r.exit_code,
              r.message.c_str(), (unsigned long long)r.steps, r.wall_s);
  EXPECT_EQ(r.exit_code, 0) << solver << ": " << r.message;
  ASSERT_FALSE(lost.empty());
  EXPECT_EQ(lost.back(), 0) << "no particle leaves the tank";
}

INSTANTIATE_TEST_SUITE_P(EverySolver, DamBreakWallImpact, ::testing::ValuesIn(solver_names()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
