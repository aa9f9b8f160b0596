// engine (fluid.adhesion, issue #16 item 6): the walls' adhesion of Akinci, Akinci & Teschner 2013
// (eq. 6: a_i = -beta sum_b Psi_b A(|x_ib|) x_ib / |x_ib|, Psi_b = rho0 V_b; eq. 7: A(r) = 0.007 / H^3.25
// (-4 r^2 / H + 6 r - 2 H)^(1/4) for H/2 < r <= H, 2D: / H^2.25), added by add_surface_tension, against a
// double-precision brute-force CPU oracle written from the paper, on random clouds of 0, 1, 7 and ~300
// particles, all in one cell, at negative coordinates, with walls and a periodic axis, 2D and 3D, float32
// and float64, alone and beside the CSF; the pass runs only when asked. Physics: a drop on a wall
// spreads further with adhesion than without.
#include <algorithm>
#include <cmath>

#include "engine/particles.h"
#include "engine/simulation.h"
#include "engine/solver_registry.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/oracle_inputs.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

enum class Walls { particles, reflect, periodic };

Scene adhesion_scene(int dim, Precision prec, Walls walls, double offset, double beta, double sigma) {
  Scene s;
  s.source = "adhesion oracle";
  s.simulation.dimension = dim;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.0, -9.81, 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = dim == 2 ? 3.0 : 2.0;
  s.fluid.speed_of_sound = 20.0;
  s.fluid.adhesion = beta;
  s.fluid.surface_tension = sigma;
  s.domain.min = {offset, offset, dim == 3 ? offset : 0.0};
  s.domain.max = {offset + 1.2, offset + 1.2, dim == 3 ? offset + 1.2 : 0.0};
  s.domain.boundary = walls == Walls::reflect ? BoundaryMode::reflect : BoundaryMode::particles;
  if (walls == Walls::periodic) s.domain.periodic = {true, false, dim == 3};
  FluidBox b;
  b.min = s.domain.min;
  b.max = {offset + 0.3, offset + 0.3, dim == 3 ? offset + 0.3 : 0.0};
  s.fluid.boxes.push_back(b);
  return s;
}

const test::CloudShape kCloud{.row = 24, .jitter = 0.3, .speed = {0.6, 0.6, 0.6}};

// Eq. 6-7 plainly: every fluid particle against every boundary particle (minimum image on periodic axes).
std::vector<Vec3> adhesion_oracle(const Model& m, const std::vector<Vec3>& x, const std::vector<Vec3>& wall,
                                  std::vector<double>* scale, int* drawn) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double H = s.fluid.support * s.fluid.spacing, beta = s.fluid.adhesion;
  const double psi = s.fluid.rest_density * m.boundary_volume;
  auto A = [&](double r) {
    if (2 * r <= H || r > H) return 0.0;
    return 0.007 / std::pow(H, d + 0.25) * std::pow(-4 * r * r / H + 6 * r - 2 * H, 0.25);
  };
  std::vector<Vec3> a(x.size(), Vec3{0, 0, 0});
  scale->assign(x.size(), 0);
  *drawn = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    for (const auto& b : wall) {
      Vec3 r{x[i][0] - b[0], x[i][1] - b[1], x[i][2] - b[2]};
      for (int c = 0; c < 3; ++c)
        if (s.domain.periodic[c]) {
          const double len = s.domain.max[c] - s.domain.min[c];
          r[c] -= len * std::round(r[c] / len);
        }
      const double l = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
      const double f = l > 0 ? beta * psi * A(l) : 0.0;
      for (int c = 0; c < 3; ++c) a[i][c] -= f * r[c] / (l > 0 ? l : 1);
      (*scale)[i] += f;
    }
    if (d == 2) a[i][2] = 0;
    *drawn += (*scale)[i] > 0;
  }
  return a;
}

}  // namespace

TEST_F(GpuTest, AdhesionMatchesTheOracle) {
  int cases = 0, checked = 0, drawn = 0;
  for (int dim : {2, 3})
    for (Precision prec : {Precision::float64, Precision::float32})
      for (Walls walls : {Walls::particles, Walls::reflect, Walls::periodic})
        for (double sigma : {0.0, 0.07})
          for (auto [n, one_cell, offset] : {std::tuple{0u, false, 0.0}, std::tuple{1u, false, 0.0},
                                             std::tuple{7u, false, -3.7}, std::tuple{301u, false, -3.7},
                                             std::tuple{40u, true, 0.0}}) {
            if (prec == Precision::float64 && !ctx().info().float64) continue;
            const bool fp64 = prec == Precision::float64;
            const std::string what = std::to_string(dim) + "D " + (fp64 ? "f64 " : "f32 ") +
                                     (walls == Walls::particles ? "walls " : walls == Walls::reflect ? "reflect " : "periodic ") +
                                     (sigma > 0 ? "csf " : "") + std::to_string(n) + (one_cell ? " in one cell" : "");
            // the same cloud with and without adhesion: the difference of the accelerations is the term
            std::vector<Vec3> acc[2], x;
            for (int with = 0; with < 2; ++with) {
              Model m = make_model(adhesion_scene(dim, prec, walls, offset, with ? 2.0 : 0.0, sigma));
              ParticleSet ps = test::oracle_cloud(m, n, one_cell, 17 * n + dim + 5 * int(walls), kCloud);
              Simulation sim(ctx(), m, false, &ps);
              sim.initialize();
              ASSERT_EQ(sim.stats().bad_pass, 0u) << what;
              acc[with] = test::read_vec3s(sim.fields()["acceleration"], n, fp64);
              EXPECT_EQ(sim.fields().has("pair_forces"), with == 1 && walls != Walls::reflect)
                  << what << ": the block only with beta > 0 and wall particles";
              if (with) x = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
            }
            Model m = make_model(adhesion_scene(dim, prec, walls, offset, 2.0, sigma));
            std::vector<Vec3> wall;
            if (walls != Walls::reflect)
              for (const auto& b : make_boundary(m).position) wall.push_back(b);
            std::vector<double> scale;
            int drawn_here = 0;
            std::vector<Vec3> e = adhesion_oracle(m, x, wall, &scale, &drawn_here);
            const double tol = fp64 ? 1e-10 : 2e-5;
            for (size_t i = 0; i < n; ++i) {
              const double rest = std::sqrt(acc[0][i][0] * acc[0][i][0] + acc[0][i][1] * acc[0][i][1] +
                                            acc[0][i][2] * acc[0][i][2]);
              for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(acc[1][i][c] - acc[0][i][c], e[i][c], tol * (scale[i] + rest) + 1e-12)
                    << what << " particle " << i << " axis " << c;
              ++checked;
            }
            drawn += drawn_here;
            ++cases;
          }
  std::printf("%d cases: %d particles checked, %d within reach of a wall\n", cases, checked, drawn);
  EXPECT_GE(cases, 100);
  EXPECT_GT(drawn, 500) << "the clouds must reach the walls, or the test checks nothing";
}

// add_surface_tension runs when CSF or adhesion (with wall particles) asks for it, in every solver.
TEST_F(GpuTest, AdhesionPassOnlyWhenAsked) {
  for (const auto& row : solver_registry())
    for (auto [beta, sigma, walls] : {std::tuple{0.0, 0.0, Walls::particles}, std::tuple{2.0, 0.0, Walls::particles},
                                      std::tuple{2.0, 0.0, Walls::reflect}, std::tuple{0.0, 0.07, Walls::particles}}) {
      Scene s = adhesion_scene(2, Precision::float32, walls, 0.0, beta, sigma);
      s.simulation.solver = solver_id(row.name);
      Model m = make_model(s);
      Plan p = make_plan(m, 100, walls == Walls::reflect ? 0 : 50, ctx().workgroup_size());
      const bool adhesion = beta > 0 && walls != Walls::reflect;
      EXPECT_EQ(std::count(p.step_passes.begin(), p.step_passes.end(), "add_surface_tension"),
                adhesion || sigma > 0 ? 1 : 0) << row.name << " beta " << beta;
      EXPECT_EQ(std::count(p.step_passes.begin(), p.step_passes.end(), "compute_colour_gradient"), sigma > 0 ? 1 : 0)
          << row.name;
      bool buffer = false;
      for (const auto& b : p.buffers) buffer |= b.name == "pair_forces";
      EXPECT_EQ(buffer, adhesion) << row.name;
    }
}

namespace {

// A 10 x 10 block (0.05 m) on the floor of a wide tank (0.35 m), no gravity, CSF sigma = 0.0728 N/m,
// support 3, artificial viscosity 0.1: the length of the floor it wets at t, the extent of the particles
// within a spacing of the floor (the first row) plus a spacing.
double contact_length(gpu::Context& ctx, double beta, double t) {
  Scene s = io::load_scene_text(R"(
[simulation]
dimension = 2
end_time = 1.0
gravity = [0.0, 0.0]
[fluid]
spacing = 0.005
support = 3.0
speed_of_sound = 5.0
viscosity_model = "artificial"
artificial_alpha = 0.1
surface_tension = 0.0728
[[fluid.box]]
min = [0.05, 0.0]
max = [0.1, 0.05]
[domain]
min = [-0.1, 0.0]
max = [0.25, 0.1]
)", "drop_on_a_wall", {"fluid.adhesion=" + std::to_string(beta)});
  Model m = make_model(s);
  Simulation sim(ctx, m);
  sim.initialize();
  while (sim.time() < t) sim.step(sim.next_dt().dt);
  io::Frame f = sim.frame(0);
  double lo = 1, hi = -1;
  for (size_t i = 0; i < f.count(); ++i)
    if (f.points[3 * i + 1] < 0.005) lo = std::min(lo, f.points[3 * i]), hi = std::max(hi, f.points[3 * i]);
  return hi >= lo ? hi - lo + 0.005 : 0.0;
}

}  // namespace

// Wetting: without adhesion nothing holds the fluid to the wall and the CSF rounds the block towards a
// disc, so its contact with the floor shrinks (it dewets); with adhesion the fluid is drawn along the
// wall and the contact grows (measured when added: 0.0500 m at t = 0; at 0.3 s 0.0383 m without,
// 0.1197 m with beta = 0.3 (ratio 3.1), 0.1689 m with beta = 1).
TEST_F(GpuTest, AdhesionSpreadsADropOnAWall) {
  const double start = contact_length(ctx(), 0.0, 0.0);
  const double without = contact_length(ctx(), 0.0, 0.3);
  const double with = contact_length(ctx(), 0.3, 0.3);
  std::printf("drop on a wall: contact %.4f m at t = 0; at 0.3 s %.4f m without adhesion, %.4f m with beta = 0.3 "
              "(ratio %.2f)\n", start, without, with, with / without);
  EXPECT_NEAR(start, 0.05, 1e-6);
  EXPECT_LT(without, start) << "without adhesion the rounding drop dewets";
  EXPECT_GT(with, 1.5 * start) << "adhesion wets the wall: the drop spreads";
  EXPECT_GT(with, 2 * without);
}

// Bad input: adhesion without wall particles would do nothing; the scene is refused with one line
// naming the file, line and column of the key (exit 2 at the CLI).
TEST(AdhesionScene, RefusedWithoutWallParticles) {
  const std::string text = R"([simulation]
dimension = 2
end_time = 0.1

[fluid]
spacing = 0.02
adhesion = 0.3

[[fluid.box]]
min = [0.0, 0.0]
max = [0.2, 0.2]

[domain]
min = [0.0, 0.0]
max = [0.5, 0.5]
)";
  auto error_of = [&](const std::vector<std::string>& sets) -> std::string {
    try {
      io::load_scene_text(text, "bad.toml", sets);
    } catch (const io::SceneError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of({}), "") << "with wall particles (the default) it is accepted";
  const std::string msg = error_of({"domain.boundary=\"reflect\""});
  EXPECT_EQ(msg.rfind("bad.toml:7:12: error: fluid.adhesion pulls the fluid towards wall particles", 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}
