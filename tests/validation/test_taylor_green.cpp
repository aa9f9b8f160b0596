// Validation (ctest -L validation, about a minute on lavapipe): the 2D Taylor-Green vortex at Re = 100
// (scenes/taylor_green_2d.toml, L/50) against U exp(-8 pi^2 nu t / L^2).
#include "engine/cases.h"
#include "engine/run.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::source_path;
using vksph::test::temp_dir;

TEST(Validation, TaylorGreen2dDecayAgainstAnalytic) {
  RunOptions o;
  o.scene = io::load_scene_file(source_path("scenes/taylor_green_2d.toml"));
  o.out_dir = temp_dir("validation_taylor_green");
  RunResult r = run_simulation(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.fluid_particles, 2500u);
  auto tg = cases::taylor_green(o.out_dir, 0.01, 1.0, 1.0);
  for (size_t i = 0; i < tg.decay.size(); i += 5)
    std::printf("t = %.2f  max|u| = %.4f  exact %.4f\n", tg.decay[i].t, tg.decay[i].max_speed, tg.decay[i].exact);
  std::printf("decay rate %.4f (exact %.4f): error %.2f %%; L2 velocity error %.2f %% at t = 1 (max %.2f %%); "
              "%llu steps, %.1f s wall\n", tg.decay_rate, tg.exact_rate, 100 * tg.rate_error,
              100 * tg.l2_velocity_error, 100 * tg.max_l2_velocity_error, (unsigned long long)r.steps, r.wall_s);
  // Thresholds: the measured values (README "Validation") with head room for another device's rounding.
  EXPECT_LT(tg.rate_error, 0.5);
  EXPECT_LT(tg.l2_velocity_error, 0.5);
}
