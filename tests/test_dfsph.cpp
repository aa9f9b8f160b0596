// DFSPH (Bender & Koschier 2015, 2017) against a double-precision brute-force CPU oracle written
// from the papers: the factor alpha_i and one constant-density iteration (predicted velocity,
// kappa, the symmetric velocity correction with Akinci's single wall term), on random clouds
// of 0, 1, 7 and ~300 particles, all in one cell, at negative coordinates, with and without walls,
// 2D and 3D, float32 and float64; and bitwise repeatability.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/simulation.h"
#include "engine/solver.h"
#include "tests/support/gpu_test.h"
#include "tests/support/inviscid_box.h"
#include "tests/support/oracle_inputs.h"
#include "tests/support/paper_kernels.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

Scene dfsph_scene(int dim, Precision prec, bool walls, double offset) {
  Scene s;
  s.source = "dfsph oracle";
  s.simulation.dimension = dim;
  s.simulation.solver = solver_id("dfsph");
  s.simulation.kernel = Kernel::cubic_spline;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.3, -9.81, dim == 3 ? 0.1 : 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = 2.0;
  s.fluid.lattice = Lattice::square;  // the oracles' prototype neighbourhoods are the square lattice's
  s.fluid.speed_of_sound = 20;
  s.fluid.viscosity = 0;
  s.dfsph.min_iterations = 1;
  s.dfsph.max_iterations = 1;        // exactly one constant-density iteration
  s.dfsph.divergence_solver = false;  // the step's velocities are the density solver's
  s.dfsph.warm_start = false;
  s.time_step.mode = TimeStepMode::fixed;
  s.time_step.dt = 2e-3;
  s.domain.min = {offset, offset, dim == 3 ? offset : 0.0};
  s.domain.max = {offset + 1.0, offset + 1.0, dim == 3 ? offset + 1.0 : 0.0};  // holds every cloud
  s.domain.boundary = walls ? BoundaryMode::particles : BoundaryMode::reflect;
  FluidBox b;
  b.min = s.domain.min;
  b.max = {offset + 0.3, offset + 0.3, dim == 3 ? offset + 0.3 : 0.0};
  s.fluid.boxes.push_back(b);
  s.output.every = 1;
  s.simulation.end_time = 1;
  return s;
}

// n particles: a compressed, jittered lattice near the floor, or all inside one grid cell; falling.
const test::CloudShape kCloud{
    .row = 18, .pitch = 0.93, .jitter = 0.15, .speed = {0.2, -0.3, 0.1}, .centre = {0.5, 0.0, 0.5}};

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct Oracle {
  const Model& m;
  std::vector<Vec3> x, wall;
  // grad_i W(x_i - x_j) from the paper's kernel
  Vec3 grad(const Vec3& r) const {
    double len = std::sqrt(dot3(r, r));
    if (len <= 0 || len >= m.support) return {0, 0, 0};
    double dw = test::paper_dw(m.scene.simulation.kernel, m.dimension, m.support, len) / len;
    return {dw * r[0], dw * r[1], dw * r[2]};
  }
  double psi() const { return m.scene.fluid.rest_density * m.boundary_volume; }
  // alpha of a full lattice neighbourhood (F = 0): rho0 / sum_j |m grad W_ij|^2, the cap of alpha_i
  double alpha_max() const {
    double S = 0;
    const int n = int(std::ceil(m.support / m.spacing)) + 1, nz = m.dimension == 3 ? n : 0;
    for (int k = -nz; k <= nz; ++k)
      for (int j = -n; j <= n; ++j)
        for (int i = -n; i <= n; ++i) {
          Vec3 g = grad({i * m.spacing, j * m.spacing, k * m.spacing});
          S += m.mass * m.mass * dot3(g, g);
        }
    return m.scene.fluid.rest_density / S;
  }
  // Bender & Koschier 2015 eq. 10 with Akinci's static wall: rho / (|F + B|^2 + sum |m grad W|^2)
  double alpha(size_t i, double rho) const {
    Vec3 F{}, B{};
    double S = 0;
    for (size_t j = 0; j < x.size(); ++j) {
      if (j == i) continue;
      Vec3 g = grad(sub(x[i], x[j]));
      for (int c = 0; c < 3; ++c) F[c] += m.mass * g[c];
      S += m.mass * m.mass * dot3(g, g);
    }
    for (const auto& b : wall) {
      Vec3 g = grad(sub(x[i], b));
      for (int c = 0; c < 3; ++c) B[c] += psi() * g[c];
    }
    Vec3 G{F[0] + B[0], F[1] + B[1], F[2] + B[2]};
    double d = dot3(G, G) + S;
    return d > 0 ? std::min(rho / d, alpha_max()) : 0.0;
  }
  // A wall particle's own constraint (dfsph.wall_constraint): rho_b = sum_b' psi W_bb' + sum_f m W_bf,
  // alpha_b = rho_b / sum_f |m grad W_bf|^2 (capped like alpha_i), and its kappa_b for one
  // constant-density iteration at the fluid velocities v (static wall: Drho_b/Dt = -sum_f m v_f.grad W_bf)
  double wall_kappa(size_t b, const std::vector<Vec3>& v, double dt) const {
    double rho = 0, S = 0, rate = 0;
    for (const auto& c : wall) rho += psi() * test::paper_w(m.scene.simulation.kernel, m.dimension, m.support,
                                                            std::sqrt(dot3(sub(wall[b], c), sub(wall[b], c))));
    for (size_t f = 0; f < x.size(); ++f) {
      Vec3 r = sub(wall[b], x[f]);
      rho += m.mass * test::paper_w(m.scene.simulation.kernel, m.dimension, m.support, std::sqrt(dot3(r, r)));
      Vec3 g = grad(r);
      S += m.mass * m.mass * dot3(g, g);
      rate -= m.mass * dot3(v[f], g);
    }
    if (S <= 0) return 0;
    double a = std::min(rho / S, alpha_max());
    return std::max(rho + dt * rate - m.scene.fluid.rest_density, 0.0) * a / (dt * dt) / rho;  // kappa_b / rho_b
  }
  // (Drho/Dt)_i = sum_j m (v_i - v_j).grad W_ij + sum_b psi v_i.grad W_ib (static walls)
  double rate(size_t i, const std::vector<Vec3>& v) const {
    double r = 0;
    for (size_t j = 0; j < x.size(); ++j)
      if (j != i) r += m.mass * dot3(sub(v[i], v[j]), grad(sub(x[i], x[j])));
    for (const auto& b : wall) r += psi() * dot3(v[i], grad(sub(x[i], b)));
    return r;
  }
};

}  // namespace

TEST_F(GpuTest, DfsphFactorAndOneDensityIterationMatchTheOracle) {
  int cases = 0;
  for (int dim : {2, 3})
    for (Precision prec : {Precision::float64, Precision::float32})
      for (bool walls : {false, true})
        for (auto [n, one_cell, offset] : {std::tuple{0u, false, 0.0}, std::tuple{1u, false, 0.0},
                                           std::tuple{7u, false, -3.7}, std::tuple{301u, false, -3.7},
                                           std::tuple{40u, true, 0.0}}) {
          if (prec == Precision::float64 && !ctx().info().float64) continue;
          const bool fp64 = prec == Precision::float64;
          Model m = make_model(dfsph_scene(dim, prec, walls, offset));
          ParticleSet ps = test::oracle_cloud(m, n, one_cell, 11 * n + dim, kCloud);
          Simulation sim(ctx(), m, false, &ps);
          sim.initialize();
          const std::string what = std::to_string(dim) + "D " + (fp64 ? "f64 " : "f32 ") + (walls ? "walls " : "") +
                                   std::to_string(n) + (one_cell ? " in one cell" : "");
          // frame 0: alpha at the sorted positions
          Oracle o{m, test::read_vec3s(sim.fluid_buffers().position, n, fp64), {}};
          for (const auto& b : make_boundary(m).position) o.wall.push_back(b);
          auto rho = test::read_reals(sim.fields()["density"], n, fp64);
          auto alpha = test::read_reals(sim.fields()["dfsph_factor"], n, fp64);
          auto v0 = test::read_vec3s(sim.fluid_buffers().velocity, n, fp64);
          const double tol = fp64 ? 1e-9 : 2e-4;
          for (size_t i = 0; i < n; ++i) {
            double want = o.alpha(i, rho[i]);
            ASSERT_NEAR(alpha[i], want, tol * std::abs(want) + 1e-30) << what << " particle " << i;
          }
          // one step: v* = v + dt g (no viscosity), one kappa, one correction; the positions then move
          const double dt = m.scene.time_step.dt;
          std::vector<Vec3> vs(n);
          for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) vs[i][c] = v0[i][c] + (c < dim ? dt * m.scene.simulation.gravity[c] : 0.0);
          std::vector<double> kappa(n);
          for (size_t i = 0; i < n; ++i)
            kappa[i] = std::max(rho[i] + dt * o.rate(i, vs) - m.scene.fluid.rest_density, 0.0) * alpha[i] / (dt * dt);
          std::vector<double> wall_k(o.wall.size(), 0.0);  // kappa_b / rho_b
          if (walls && m.scene.dfsph.wall_constraint)
            for (size_t b = 0; b < o.wall.size(); ++b) wall_k[b] = o.wall_kappa(b, vs, dt);
          std::vector<Vec3> want_v = vs;
          for (size_t i = 0; i < n; ++i) {
            for (size_t j = 0; j < n; ++j) {
              if (j == i) continue;
              Vec3 g = o.grad(sub(o.x[i], o.x[j]));
              double f = dt * m.mass * (kappa[i] / rho[i] + kappa[j] / rho[j]);
              for (int c = 0; c < 3; ++c) want_v[i][c] -= f * g[c];
            }
            for (size_t b = 0; b < o.wall.size(); ++b) {
              Vec3 g = o.grad(sub(o.x[i], o.wall[b]));
              for (int c = 0; c < 3; ++c)
                want_v[i][c] -= dt * (o.psi() * kappa[i] / rho[i] + m.mass * wall_k[b]) * g[c];
            }
          }
          // the step re-sorts: compare by stable id
          auto ids_before = sim.fluid_buffers().id.read<uint32_t>(n);
          sim.step(dt);
          auto ids = sim.fluid_buffers().id.read<uint32_t>(n);
          auto x1 = test::read_vec3s(sim.fluid_buffers().position, n, fp64);
          auto v1 = test::read_vec3s(sim.fluid_buffers().velocity, n, fp64);
          std::vector<size_t> where(n);
          for (size_t i = 0; i < n; ++i) where[ids_before[i]] = i;
          double vscale = 0.5;
          for (size_t k = 0; k < n; ++k) {
            size_t i = where[ids[k]];  // the particle at sorted slot k was at slot i before the step
            bool inside = true;
            for (int a = 0; a < dim; ++a)
              inside &= x1[k][a] > m.scene.domain.min[a] && x1[k][a] < m.scene.domain.max[a];
            if (!inside) continue;  // the domain handling of integrate changed it
            for (int c = 0; c < dim; ++c)
              ASSERT_NEAR(v1[k][c], want_v[i][c], (fp64 ? 1e-9 : 3e-4) * vscale) << what << " particle " << i;
          }
          EXPECT_EQ(sim.stats().solver.iterations, 1) << what;
          ++cases;
        }
  EXPECT_GE(cases, 20);
}

TEST_F(GpuTest, DfsphRunsAreBitwiseRepeatable) {
  for (Precision prec : {Precision::float32, Precision::float64}) {
    if (prec == Precision::float64 && !ctx().info().float64) continue;
    Scene s = dfsph_scene(2, prec, true, 0.0);
    s.dfsph = Scene::Dfsph{};  // the defaults: both solvers, warm start
    Model m = make_model(s);
    std::vector<uint8_t> first;
    for (int run = 0; run < 2; ++run) {
      Simulation sim(ctx(), m);
      sim.initialize();
      for (int k = 0; k < 12; ++k) sim.step(sim.next_dt().dt);
      auto bytes = sim.raw_state("position");
      auto v = sim.raw_state("velocity");
      bytes.insert(bytes.end(), v.begin(), v.end());
      if (run == 0) first = bytes;
      else EXPECT_EQ(bytes, first);
      EXPECT_GT(sim.stats().solver.iterations, 0);
      EXPECT_EQ(sim.stats().bad_pass, 0u);
    }
  }
}

// Issue #16 item 1 / #17: DFSPH does not gain energy in the inviscid closed box of test_wcsph.cpp (a
// 0.1 x 0.2 m column collapsing in a 0.3 x 0.3 m box, dx 0.01, no viscosity pass, to 0.6 s), with the
// walls' own constraint (the default). DFSPH starts at rest density (no elastic store), so kinetic +
// gravitational energy may exceed its start only by 0.5 % (the impacts' integration error), as PCISPH's.
TEST_F(GpuTest, DfsphEnergyDoesNotRiseInAnInviscidClosedBox) {
  vksph::test::expect_no_energy_gain_in_the_inviscid_box(ctx(), "dfsph");
}

// The walls' own constraint is recorded only where a scene has wall particles and the key is on
// (PCISPH and DFSPH), with its buffers; otherwise only 16-byte stand-ins exist.
TEST(WallConstraintPlan, PassesAndBuffersOnlyWithWallParticlesAndTheKey) {
  auto passes = [](const Plan& p) {
    std::string all;
    for (const auto& x : p.step_passes) all += x + " ";
    for (const auto& x : p.setup_passes) all += x + " ";
    return all;
  };
  auto has = [](const Plan& p, const std::string& name) {
    for (const auto& b : p.buffers)
      if (b.name == name) return true;
    return false;
  };
  for (const char* solver : {"dfsph", "pcisph"}) {
    const std::string pass = std::string(solver) == "dfsph" ? "dfsph_wall_error" : "pcisph_wall_pressure";
    const std::string list = std::string(solver) + "_wall_list";
    for (int variant = 0; variant < 3; ++variant) {  // on, key off, no wall particles
      Scene s = dfsph_scene(2, Precision::float32, variant != 2, 0.0);
      s.simulation.solver = solver_id(solver);
      s.dfsph.wall_constraint = s.pcisph.wall_constraint = variant != 1;
      Plan p = make_plan(make_model(s), 1000, variant == 2 ? 0 : 400, 64);
      const bool on = variant == 0;
      EXPECT_EQ(passes(p).find(pass) != std::string::npos, on) << solver << " variant " << variant;
      EXPECT_EQ(has(p, list), on) << solver << " variant " << variant;
    }
  }
}
