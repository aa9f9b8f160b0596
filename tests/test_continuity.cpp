// Continuity density (fluid.density = "continuity", shaders/reorder_density.comp +
// continuity_density.comp) against a double-precision brute-force CPU oracle written from the papers:
// rho_i(t + dt) = rho_i(t) + dt (sum_j m (v_i - v_j) . grad W_ij + sum_b rho0 V_b v_i . grad W_ib +
// delta h c D_i), D_i Molteni & Colagrossi 2009's diffusion or Fourtakas et al. 2019's with the
// hydrostatic part subtracted; p from the EOS. One WCSPH step from random clouds of 0, 1, 7 and ~300
// particles, all in one cell, at negative coordinates, with walls and with a periodic axis, 2D and 3D,
// float32 and float64. And: only WCSPH takes the key.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/simulation.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/oracle_inputs.h"
#include "tests/support/paper_kernels.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

Scene continuity_scene(int dim, Precision prec, bool periodic, DensityDiffusion diffusion, double offset) {
  Scene s;
  s.source = "continuity oracle";
  s.simulation.dimension = dim;
  s.simulation.kernel = Kernel::cubic_spline;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.0, -9.81, 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = 2.0;
  s.fluid.speed_of_sound = 20;
  s.fluid.viscosity = 0;
  s.fluid.density = DensityMode::continuity;
  s.fluid.density_diffusion = diffusion;
  s.time_step.mode = TimeStepMode::fixed;
  s.time_step.dt = 2e-3;
  s.domain.min = {offset, offset, dim == 3 ? offset : 0.0};
  s.domain.max = {offset + 1.2, offset + 1.2, dim == 3 ? offset + 1.2 : 0.0};
  if (periodic) s.domain.periodic = {true, false, false};
  s.output.fields = {"active"};
  FluidBox b;
  b.min = s.domain.min;
  b.max = {offset + 0.3, offset + 0.3, dim == 3 ? offset + 0.3 : 0.0};
  s.fluid.boxes.push_back(b);
  return s;
}

// n particles: a compressed, jittered lattice (rows of 20 in 2D; 301 particles stay well inside the
// domain), or all inside one grid cell; random velocities.
const test::CloudShape kCloud{.row = 20, .pitch = 0.97, .jitter = 0.2, .speed = {0.4, 0.4, 0.4}};

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct State {
  std::vector<Vec3> x, v;
  std::vector<double> rho, p;
  std::vector<int64_t> active;  // 0: the particle left the domain (integrate froze it; the grid skips it)
};

State state_of(const io::Frame& f) {
  State s;
  const auto& v = test::point_array(f, "velocity").real;
  for (size_t i = 0; i < f.count(); ++i) {
    s.x.push_back({f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]});
    s.v.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
  }
  s.rho = test::point_array(f, "density").real;
  s.p = test::point_array(f, "pressure").real;
  s.active = test::point_array(f, "active").integer;
  return s;
}

// The papers' update, plainly (by stable id): new positions and velocities, the last step's density.
std::vector<double> oracle(const Model& m, const State& now, const std::vector<double>& rho_prev,
                           const std::vector<Vec3>& wall, double dt, std::vector<double>* scale) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double H = m.support, h = H / 2, rho0 = s.fluid.rest_density, B = m.eos_stiffness;
  auto image = [&](Vec3 r) {
    for (int a = 0; a < 3; ++a)
      if (s.domain.periodic[a]) {
        double len = s.domain.max[a] - s.domain.min[a];
        r[a] -= len * std::round(r[a] / len);
      }
    return r;
  };
  auto dW = [&](double r) { return r > 0 && r < H ? test::paper_dw(s.simulation.kernel, d, H, r) : 0.0; };
  // Tait's density at pressure p (Fourtakas et al. 2019's rho^H)
  auto rho_h = [&](double p) { return rho0 * (std::pow(1 + p / B, 1.0 / 7.0) - 1); };
  const size_t n = now.x.size();
  std::vector<double> out(n);
  scale->assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    double rate = 0, diff = 0, sc = 0;
    for (size_t j = 0; j < n; ++j) {
      Vec3 r = image(sub(now.x[i], now.x[j]));
      double len = std::sqrt(dot3(r, r));
      if (j == i || len >= H || !now.active[j]) continue;
      double g = dW(len) / len;
      double t = m.mass * g * dot3(sub(now.v[i], now.v[j]), r);
      rate += t;
      sc += std::abs(t);
      if (s.fluid.density_diffusion != DensityDiffusion::none) {
        double dr = rho_prev[j] - rho_prev[i];
        if (s.fluid.density_diffusion == DensityDiffusion::fourtakas) dr -= rho_h(rho0 * dot3(s.simulation.gravity, sub(now.x[j], now.x[i])));
        // V_j psi_ij . grad W_ij, psi_ij = 2 dr (x_j - x_i) / |x_j - x_i|^2 (Molteni & Colagrossi 2009)
        double t2 = s.fluid.density_diffusion_delta * h * m.speed_of_sound * (m.mass / rho_prev[j]) * 2 * dr *
                    dot3(sub(now.x[j], now.x[i]), {g * r[0], g * r[1], g * r[2]}) / (len * len);
        diff += t2;
        sc += std::abs(t2);
      }
    }
    for (const auto& b : wall) {
      Vec3 r = image(sub(now.x[i], b));
      double len = std::sqrt(dot3(r, r));
      if (len >= H) continue;
      double t = rho0 * m.boundary_volume * dW(len) / len * dot3(now.v[i], r);
      rate += t;
      sc += std::abs(t);
    }
    out[i] = rho_prev[i] + dt * (rate + diff);
    (*scale)[i] = rho_prev[i] + dt * sc;
  }
  return out;
}

}  // namespace

TEST_F(GpuTest, ContinuityDensityMatchesTheOracle) {
  int cases = 0, compared = 0;
  double largest_change = 0;
  for (int dim : {2, 3})
    for (Precision prec : {Precision::float64, Precision::float32})
      for (bool periodic : {false, true})
        for (DensityDiffusion diff : {DensityDiffusion::none, DensityDiffusion::molteni, DensityDiffusion::fourtakas})
          for (auto [n, one_cell, offset] : {std::tuple{0u, false, 0.0}, std::tuple{1u, false, 0.0},
                                             std::tuple{7u, false, -3.7}, std::tuple{301u, false, -3.7},
                                             std::tuple{40u, true, 0.0}}) {
            if (prec == Precision::float64 && !ctx().info().float64) continue;
            const bool fp64 = prec == Precision::float64;
            Model m = make_model(continuity_scene(dim, prec, periodic, diff, offset));
            ParticleSet ps = test::oracle_cloud(m, n, one_cell, 17 * n + dim + 3 * int(diff) + periodic, kCloud);
            Simulation sim(ctx(), m, false, &ps);
            sim.initialize();
            const std::string what = std::to_string(dim) + "D " + (fp64 ? "f64 " : "f32 ") +
                                     (periodic ? "periodic " : "walls ") + std::to_string(int(diff)) + " " +
                                     std::to_string(n) + (one_cell ? " in one cell" : "");
            State before = state_of(sim.frame(0));
            const double dt = m.scene.time_step.dt;
            sim.step(dt);
            ASSERT_EQ(sim.stats().bad_pass, 0u) << what;
            State after = state_of(sim.frame(1));
            std::vector<Vec3> wall = make_boundary(m).position;
            std::vector<double> scale;
            std::vector<double> want = oracle(m, after, before.rho, wall, dt, &scale);
            const double tol = fp64 ? 1e-12 : 2e-6;
            for (size_t i = 0; i < n; ++i) {
              if (!after.active[i]) continue;  // left the domain in the step (the one-cell cloud bursts)
              ++compared;
              ASSERT_NEAR(after.rho[i], want[i], tol * scale[i]) << what << " particle " << i;
              double pw = m.eos_stiffness * (std::pow(want[i] / m.scene.fluid.rest_density, 7) - 1);
              if (m.clamp_pressure) pw = std::max(pw, 0.0);
              ASSERT_NEAR(after.p[i], pw, 7 * m.eos_stiffness * tol * scale[i] / m.scene.fluid.rest_density + 1e-9)
                  << what << " particle " << i;
              largest_change = std::max(largest_change, std::abs(want[i] - before.rho[i]) / before.rho[i]);
            }
            ++cases;
          }
  EXPECT_GE(cases, 100);
  EXPECT_GT(compared, 5000);
  EXPECT_GT(largest_change, 1e-4) << "the step must change the density, or the test checks nothing";
}

TEST(ContinuityKeys, OnlyWcsphTakesContinuity) {
  const std::string base = "[simulation]\ndimension = 2\nend_time = 0\n[fluid]\nspacing = 0.1\ndensity = \"continuity\"\n"
                           "density_diffusion = \"fourtakas\"\n[[fluid.box]]\nmin = [0, 0]\nmax = [1, 1]\n[domain]\n"
                           "min = [0, 0]\nmax = [1, 1]\n";
  EXPECT_NO_THROW(io::load_scene_text(base, "c.toml"));
  for (const char* solver : {"pcisph", "dfsph"}) {
    try {
      io::load_scene_text(base, "c.toml", {std::string("simulation.solver=\"") + solver + "\""});
      ADD_FAILURE() << solver << " must refuse fluid.density = \"continuity\"";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("c.toml:6:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("wcsph"), std::string::npos) << e.what();
    }
  }
  try {
    io::load_scene_text("[simulation]\ndimension = 2\nend_time = 0\n[fluid]\nspacing = 0.1\ndensity_diffusion = \"molteni\"\n"
                        "[[fluid.box]]\nmin = [0, 0]\nmax = [1, 1]\n[domain]\nmin = [0, 0]\nmax = [1, 1]\n",
                        "d.toml");
    ADD_FAILURE() << "density_diffusion without continuity";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("d.toml:6:"), std::string::npos) << e.what();
  }
}

// The passes and the array exist only when the scene asks for the continuity density; frame 0 is the summation.
TEST_F(GpuTest, ContinuityPassesOnlyWhenAsked) {
  for (bool on : {false, true}) {
    Scene s = continuity_scene(2, Precision::float32, false, DensityDiffusion::fourtakas, 0.0);
    if (!on) s.fluid.density = DensityMode::summation, s.fluid.density_diffusion = DensityDiffusion::none;
    Plan p = make_plan(make_model(s), 100, 50, ctx().workgroup_size());
    auto has = [&](const std::vector<std::string>& passes, const std::string& pass) {
      return std::find(passes.begin(), passes.end(), pass) != passes.end();
    };
    EXPECT_EQ(has(p.step_passes, "continuity_density"), on);
    EXPECT_EQ(has(p.step_passes, "reorder_density"), on);
    EXPECT_EQ(has(p.step_passes, "compute_density"), !on);
    EXPECT_TRUE(has(p.setup_passes, "compute_density"));
    bool buffer = false;
    for (const auto& b : p.buffers) buffer |= b.name == "density_previous";
    EXPECT_EQ(buffer, on);
  }
}
