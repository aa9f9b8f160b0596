// Particle shifting (fluid.shifting = "fickian", shaders/compute_shift.comp + apply_shift.comp)
// against a double-precision brute-force CPU oracle written from the papers: Lind et al. 2012's
// concentration gradient with its anti-clustering term, Skillen et al. 2013's D = A h |v| dt, the
// free-surface rule (div r below the threshold: only the tangential part), the cap, the velocity's
// Taylor correction and the domain rules; on random clouds of 0, 1, 7 and ~300 particles, all in one
// cell, at negative coordinates, with walls, with reflecting faces and with periodic axes, 2D and 3D,
// float32 and float64. And: a perfect periodic lattice is not shifted; the passes exist only when asked.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/simulation.h"
#include "tests/support/gpu_test.h"
#include "tests/support/oracle_inputs.h"
#include "tests/support/paper_kernels.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

enum class Walls { particles, reflect, periodic };

Scene shift_scene(int dim, Precision prec, Walls walls, double offset) {
  Scene s;
  s.source = "shifting oracle";
  s.simulation.dimension = dim;
  s.simulation.kernel = dim == 2 ? Kernel::wendland_c2 : Kernel::cubic_spline;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.0, -9.81, 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = dim == 2 ? 3.0 : 2.0;
  s.fluid.speed_of_sound = 20;
  s.fluid.shifting = Shifting::fickian;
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

// n particles: a jittered lattice filling the domain's lower part up to a free surface (rows of 24 in
// 2D, the domain's width, so the lattice wraps across a periodic x, with a wider gap behind the
// periodic face), or all inside one grid cell; random velocities.
const test::CloudShape kCloud{.row = 24, .jitter = 0.3, .speed = {0.6, 0.6, 0.6}, .gap_at_periodic_face = true};

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm3(const Vec3& a) { return std::sqrt(dot3(a, a)); }

struct Expected {
  std::vector<Vec3> x, v;
  std::vector<int> surface;     // 1: div r below the threshold
  std::vector<double> margin;   // |div r - threshold|: a float32 run may classify the closest ones otherwise
  int limited = 0, shifted = 0;
};

// The papers' shift, plainly: every pair, the minimum image on periodic axes.
Expected oracle(const Model& m, const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                const std::vector<double>& rho, const std::vector<Vec3>& wall, double dt) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double H = m.support, h = H / 2;
  auto W = [&](double r) { return test::paper_w(s.simulation.kernel, d, H, r); };
  auto image = [&](Vec3 r) {
    for (int a = 0; a < 3; ++a)
      if (s.domain.periodic[a]) {
        double len = s.domain.max[a] - s.domain.min[a];
        r[a] -= len * std::round(r[a] / len);
      }
    return r;
  };
  auto grad = [&](const Vec3& r) -> Vec3 {
    double len = norm3(r);
    if (len <= 0 || len >= H) return {0, 0, 0};
    double g = test::paper_dw(s.simulation.kernel, d, H, len) / len;
    return {g * r[0], g * r[1], g * r[2]};
  };
  const double w_dx = W(m.spacing);
  auto cluster = [&](double r) { return 1 + 0.2 * std::pow(W(r) / w_dx, 4); };  // Lind 2012, R = 0.2, n = 4
  Expected e;
  const size_t n = x.size();
  e.x = x, e.v = v;
  e.surface.assign(n, 0);
  e.margin.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    Vec3 gc{0, 0, 0}, gv[3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    double div_r = 0;
    for (size_t j = 0; j < n; ++j) {
      Vec3 r = image(sub(x[i], x[j]));
      if (j == i || norm3(r) >= H) continue;
      Vec3 g = grad(r);
      double V = m.mass / rho[j];
      for (int c = 0; c < 3; ++c) gc[c] += V * cluster(norm3(r)) * g[c];
      div_r -= V * dot3(r, g);
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) gv[a][c] += V * (v[j][a] - v[i][a]) * g[c];
    }
    for (const auto& b : wall) {
      Vec3 r = image(sub(x[i], b));
      if (norm3(r) >= H) continue;
      Vec3 g = grad(r);
      for (int c = 0; c < 3; ++c) gc[c] += m.boundary_volume * cluster(norm3(r)) * g[c];
      div_r -= m.boundary_volume * dot3(r, g);
    }
    const double D = s.fluid.shifting_coefficient * h * norm3(v[i]) * dt;  // Skillen et al. 2013
    Vec3 dr{-D * gc[0], -D * gc[1], -D * gc[2]};
    const double threshold = s.fluid.shifting_surface_threshold * d;
    e.margin[i] = std::abs(div_r - threshold);
    if (div_r < threshold) {  // Lind 2012: no shifting normal to the free surface
      e.surface[i] = 1;
      double gl = norm3(gc);
      if (gl > 0) {
        double k = dot3(dr, gc) / (gl * gl);
        for (int c = 0; c < 3; ++c) dr[c] -= k * gc[c];
      }
    }
    const double cap = s.fluid.shifting_max * m.spacing;
    if (norm3(dr) > cap) {
      double f = cap / norm3(dr);
      for (auto& c : dr) c *= f;
      ++e.limited;
    }
    if (d == 2) dr[2] = 0;
    e.shifted += norm3(dr) > 1e-3 * m.spacing;
    for (int a = 0; a < 3; ++a) e.v[i][a] = a < d ? v[i][a] + dot3(gv[a], dr) : v[i][a];
    for (int a = 0; a < d; ++a) {
      double lo = s.domain.min[a], hi = s.domain.max[a], p = x[i][a] + dr[a];
      if (s.domain.periodic[a]) {
        p = lo + std::fmod(std::fmod(p - lo, hi - lo) + (hi - lo), hi - lo);
      } else {
        p = std::clamp(p, lo, hi);
      }
      e.x[i][a] = p;
    }
  }
  return e;
}

}  // namespace

TEST_F(GpuTest, FickianShiftMatchesTheOracle) {
  int cases = 0, surface = 0, interior = 0, limited = 0, shifted = 0, periodic_wraps = 0;
  for (int dim : {2, 3})
    for (Precision prec : {Precision::float64, Precision::float32})
      for (Walls walls : {Walls::particles, Walls::reflect, Walls::periodic})
        for (auto [n, one_cell, offset] : {std::tuple{0u, false, 0.0}, std::tuple{1u, false, 0.0},
                                           std::tuple{7u, false, -3.7}, std::tuple{301u, false, -3.7},
                                           std::tuple{40u, true, 0.0}}) {
          if (prec == Precision::float64 && !ctx().info().float64) continue;
          const bool fp64 = prec == Precision::float64;
          Model m = make_model(shift_scene(dim, prec, walls, offset));
          ParticleSet ps = test::oracle_cloud(m, n, one_cell, 13 * n + dim + 7 * int(walls), kCloud);
          Simulation sim(ctx(), m, false, &ps);
          sim.initialize();
          const std::string what = std::to_string(dim) + "D " + (fp64 ? "f64 " : "f32 ") +
                                   (walls == Walls::particles ? "walls " : walls == Walls::reflect ? "reflect " : "periodic ") +
                                   std::to_string(n) + (one_cell ? " in one cell" : "");
          // the sorted state the step's dynamics left, and a step size that makes some shifts hit the cap
          auto x0 = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
          auto v0 = test::read_vec3s(sim.fluid_buffers().velocity, n, fp64);
          auto rho = test::read_reals(sim.fields()["density"], n, fp64);
          std::vector<Vec3> wall;
          if (walls != Walls::reflect)
            for (const auto& b : make_boundary(m).position) wall.push_back(b);
          const double dt = 0.02;
          Expected e = oracle(m, x0, v0, rho, wall, dt);
          sim.shift(dt);
          ASSERT_EQ(sim.stats().bad_pass, 0u) << what;
          auto x1 = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
          auto v1 = test::read_vec3s(sim.fluid_buffers().velocity, n, fp64);
          auto flags = test::read_reals(sim.fields()["shift"], 4 * n, fp64);
          const double xtol = fp64 ? 1e-11 : 3e-6, vtol = fp64 ? 1e-10 : 2e-5;
          for (size_t i = 0; i < n; ++i) {
            if (e.margin[i] < (fp64 ? 1e-9 : 1e-4)) continue;  // at the threshold: either side is right
            ASSERT_EQ(int(flags[4 * i + 3]), e.surface[i]) << what << " particle " << i << " surface flag";
            for (int a = 0; a < 3; ++a) {
              double dx = x1[i][a] - e.x[i][a];
              if (m.scene.domain.periodic[a]) {
                double len = m.scene.domain.max[a] - m.scene.domain.min[a];
                dx -= len * std::round(dx / len);
                periodic_wraps += std::abs(x1[i][a] - x0[i][a]) > 0.5 * len;
              }
              ASSERT_NEAR(dx, 0.0, xtol) << what << " particle " << i << " axis " << a << ": from " << x0[i][0] << ", "
                                         << x0[i][1] << " to " << x1[i][0] << ", " << x1[i][1] << ", expected "
                                         << e.x[i][0] << ", " << e.x[i][1] << " surface " << e.surface[i];
              ASSERT_NEAR(v1[i][a], e.v[i][a], vtol) << what << " particle " << i << " axis " << a;
            }
            surface += e.surface[i], interior += !e.surface[i];
          }
          limited += e.limited, shifted += e.shifted;
          ++cases;
        }
  EXPECT_GE(cases, 60);
  std::printf("%d cases: %d surface, %d interior particles, %d capped, %d shifted, %d wrapped\n", cases, surface,
              interior, limited, shifted, periodic_wraps);
  // the test must see every branch, or it checks nothing there
  EXPECT_GT(surface, 100);
  EXPECT_GT(interior, 100);
  EXPECT_GT(limited, 10);
  EXPECT_GT(shifted, 500);
  EXPECT_GT(periodic_wraps, 0) << "some shifts must cross the periodic face";
}

// A perfect lattice filling a periodic box is in equilibrium: grad C = 0 by symmetry, so nothing moves,
// and a uniform velocity is not changed by the Taylor correction.
TEST_F(GpuTest, AFullPeriodicLatticeIsNotShifted) {
  for (int dim : {2, 3}) {
    Scene s = shift_scene(dim, Precision::float64, Walls::periodic, 0.0);
    if (!ctx().info().float64) s.simulation.precision = Precision::float32;
    s.domain.periodic = {true, true, dim == 3};
    s.domain.max = {0.6, 0.6, dim == 3 ? 0.6 : 0.0};
    s.simulation.gravity = {0, 0, 0};
    s.fluid.boxes[0].min = s.domain.min;
    s.fluid.boxes[0].max = s.domain.max;
    s.fluid.boxes[0].velocity = {0.4, -0.3, dim == 3 ? 0.2 : 0.0};
    Model m = make_model(s);
    Simulation sim(ctx(), m);
    sim.initialize();
    const bool fp64 = s.simulation.precision == Precision::float64;
    const uint32_t n = sim.fluid_count();
    auto x0 = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
    sim.shift(0.05);
    auto x1 = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
    auto v1 = test::read_vec3s(sim.fluid_buffers().velocity, n, fp64);
    auto flags = test::read_reals(sim.fields()["shift"], 4 * n, fp64);
    const double tol = fp64 ? 1e-12 : 1e-6;
    for (uint32_t i = 0; i < n; ++i) {
      for (int a = 0; a < dim; ++a) {
        ASSERT_NEAR(x1[i][a], x0[i][a], tol) << dim << "D particle " << i;
        ASSERT_NEAR(v1[i][a], s.fluid.boxes[0].velocity[a], tol) << dim << "D particle " << i;
      }
      ASSERT_EQ(flags[4 * i + 3], 0.0) << "no free surface in a full periodic box";
    }
  }
}

// The passes and arrays exist only when the scene asks for shifting, and then in every solver's step.
TEST_F(GpuTest, ShiftingPassesOnlyWhenAsked) {
  for (const auto& row : solver_registry())
    for (bool on : {false, true}) {
      Scene s = shift_scene(2, Precision::float32, Walls::particles, 0.0);
      s.simulation.solver = solver_id(row.name);
      s.fluid.shifting = on ? Shifting::fickian : Shifting::none;
      Model m = make_model(s);
      Plan p = make_plan(m, 100, 50, ctx().workgroup_size());
      auto has = [&](const std::string& pass) {
        return std::find(p.step_passes.begin(), p.step_passes.end(), pass) != p.step_passes.end();
      };
      EXPECT_EQ(has("compute_shift"), on) << row.name;
      EXPECT_EQ(has("apply_shift"), on) << row.name;
      // the step ends with the shift (and, with the neighbour lists, the lists at the shifted positions)
      if (on && m.neighbour_lists) {
        ASSERT_GE(p.step_passes.size(), 2u);
        EXPECT_EQ(p.step_passes[p.step_passes.size() - 2], "apply_shift") << row.name;
        EXPECT_EQ(p.step_passes.back(), "build_neighbour_lists") << row.name;
      } else if (on) {
        EXPECT_EQ(p.step_passes.back(), "apply_shift") << row.name << ": the step ends with the shift";
      }
      bool buffer = false;
      for (const auto& b : p.buffers) buffer |= b.name == "shift" || b.name == "shift_velocity";
      EXPECT_EQ(buffer, on) << row.name;
    }
}
