// engine (surface tension, Becker & Teschner 2007 cohesion): with no gravity a square of fluid
// relaxes towards a circle (2D) and a cube towards a sphere (3D); without surface tension it keeps
// its corners. Shape measure: the largest distance from the centroid over the side length
// (square: 0.707 minus half a spacing, circle of equal area: 0.564).
#include <cmath>

#include "engine/simulation.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

Scene block_scene(int dim, double sigma) {
  std::string v = dim == 2 ? "" : ", 0.0";
  std::string text = "[simulation]\ndimension = " + std::to_string(dim) + "\nend_time = 1.0\ngravity = [0.0, 0.0" + v +
                     "]\n[fluid]\nspacing = " + (dim == 2 ? "0.005" : "0.01") +
                     "\nspeed_of_sound = 5.0\nviscosity_model = \"artificial\"\nartificial_alpha = 0.1\n"
                     "surface_tension = " + std::to_string(sigma) +
                     "\n[[fluid.box]]\nmin = [0.0, 0.0" + v + "]\nmax = [0.1, 0.1" + (dim == 2 ? "" : ", 0.1") +
                     "]\n[domain]\nmin = [-0.1, -0.1" + (dim == 2 ? "" : ", -0.1") + "]\nmax = [0.2, 0.2" +
                     (dim == 2 ? "" : ", 0.2") + "]\n";
  return io::load_scene_text(text, "surface_tension_block");
}

// Largest distance from the centroid over the side after simulating until t.
double corner_reach(gpu::Context& ctx, int dim, double sigma, double t) {
  Model m = make_model(block_scene(dim, sigma));
  Simulation sim(ctx, m);
  sim.initialize();
  while (sim.time() < t) sim.step(sim.next_dt().dt);
  io::Frame f = sim.frame(0);
  double c[3] = {0, 0, 0};
  const size_t n = f.count();
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) c[a] += f.points[3 * i + a] / double(n);
  double rmax = 0;
  for (size_t i = 0; i < n; ++i) {
    double r2 = 0;
    for (int a = 0; a < 3; ++a) r2 += std::pow(f.points[3 * i + a] - c[a], 2);
    rmax = std::max(rmax, std::sqrt(r2));
  }
  return rmax / 0.1;
}

}  // namespace

TEST_F(GpuTest, SurfaceTensionRoundsASquareAndNothingElseDoes) {
  const double start = corner_reach(ctx(), 2, 0.0728, 0.0);
  EXPECT_NEAR(start, std::sqrt(0.5) * 0.95, 0.01) << "square of 20 x 20 particles";
  const double with = corner_reach(ctx(), 2, 0.0728, 0.5);
  const double without = corner_reach(ctx(), 2, 0.0, 0.5);
  EXPECT_LT(with, start - 0.03) << "the corners pull in (measured 0.672 -> 0.633 in 0.5 s)";
  EXPECT_GT(with, 0.55) << "not below a circle of equal area";
  EXPECT_NEAR(without, start, 0.005) << "without surface tension the square keeps its corners";
}

TEST_F(GpuTest, SurfaceTensionRoundsACube) {
  const double start = corner_reach(ctx(), 3, 0.0, 0.0);
  const double with = corner_reach(ctx(), 3, 0.0728, 0.3);
  const double without = corner_reach(ctx(), 3, 0.0, 0.3);
  EXPECT_LT(with, start - 0.02) << "corners of the cube pull in";
  EXPECT_NEAR(without, start, 0.005);
}
