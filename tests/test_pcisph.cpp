// engine/simulation (PCISPH, Solenthaler & Pajarola 2009): the predictive-corrective loop against a
// brute-force double-precision CPU oracle (the papers' kernels, tests/support/paper_kernels.h, and
// its own delta from eq. 8), delta checked physically on a compressed periodic lattice, the
// device-side exit test, repeatability, and the plan (PCISPH buffers and passes only when the scene
// asks for PCISPH).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>

#include "engine/simulation.h"
#include "engine/solvers/pcisph.h"
#include "tests/support/gpu_test.h"
#include "tests/support/inviscid_box.h"
#include "tests/support/paper_kernels.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

Scene pcisph_scene(int dim, Kernel k, Precision prec, int iterations) {
  Scene s;
  s.source = "pcisph oracle";
  s.simulation.dimension = dim;
  s.simulation.solver = solver_id("pcisph");
  s.simulation.kernel = k;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.3, -9.81, dim == 3 ? 0.1 : 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = 2.0;
  s.fluid.lattice = Lattice::square;  // oracle_delta's prototype is the square lattice's
  s.fluid.speed_of_sound = 20;
  s.fluid.viscosity_model = ViscosityModel::laminar;
  s.fluid.viscosity = 1e-2;
  s.pcisph.min_iterations = iterations;
  s.pcisph.max_iterations = iterations;
  s.pcisph.max_density_error = 1e-9;  // never converged early: exactly `iterations` iterations
  s.time_step.mode = TimeStepMode::fixed;
  s.time_step.dt = 2e-3;
  s.domain.min = {-0.2, -0.1, dim == 3 ? -0.3 : 0.0};
  s.domain.max = {0.3, 0.35, dim == 3 ? 0.05 : 0.0};
  FluidBox b;
  b.min = s.domain.min;
  b.max = s.domain.max;
  s.fluid.boxes.push_back(b);
  return s;
}

double dist(const Vec3& x, const Vec3& y, Vec3* r) {
  for (int c = 0; c < 3; ++c) (*r)[c] = x[c] - y[c];
  return std::sqrt((*r)[0] * (*r)[0] + (*r)[1] * (*r)[1] + (*r)[2] * (*r)[2]);
}

// Eq. 8: delta = 1 / (beta' sum_j |grad W_ij|^2), beta' = 2 (m / rho0)^2 dt^2, over a prototype
// particle with a full neighbourhood: the lattice of the scene's spacing around it, every point
// within the support (sum_j grad W_ij = 0 there, so the paper's (sum grad W)^2 term vanishes).
double oracle_delta(const Model& m, double dt) {
  const Scene& s = m.scene;
  const int d = m.dimension, n = int(std::ceil(m.support / m.spacing)) + 1;
  double g2 = 0;
  for (int k = (d == 3 ? -n : 0); k <= (d == 3 ? n : 0); ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        double r = m.spacing * std::sqrt(double(i * i + j * j + k * k));
        if (r > 0 && r < m.support) g2 += std::pow(vksph::test::paper_dw(s.simulation.kernel, d, m.support, r), 2);
      }
  const double v = m.mass / s.fluid.rest_density;
  return 1.0 / (2.0 * v * v * dt * dt * g2);
}

struct PcisphOracle {
  std::vector<double> p;         // pressure after the last iteration
  std::vector<Vec3> x, v;        // state after the step
  std::vector<double> scale;     // sum of |acceleration terms| per particle, the error scale
  double delta = 0;
};

// Alg. 1 of Solenthaler & Pajarola 2009 as DESIGN.md §2 states it, written out plainly.
PcisphOracle oracle(const Model& m, const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                    const std::vector<Vec3>& xb, double dt, int iterations) {
  const Scene& s = m.scene;
  const Kernel k = s.simulation.kernel;
  const int d = m.dimension;
  const double H = m.support, h = H / 2, rho0 = s.fluid.rest_density, Vb = m.boundary_volume;
  auto W = [&](double len) { return vksph::test::paper_w(k, d, H, len); };
  auto dW = [&](double len) { return vksph::test::paper_dw(k, d, H, len); };
  const Vec3 g = s.simulation.gravity;
  const size_t n = x.size();
  auto grad = [&](const Vec3& rr, double len) {
    Vec3 out{0, 0, 0};
    if (len > 0)
      for (int c = 0; c < 3; ++c) out[c] = dW(len) / len * rr[c];
    return out;
  };
  Vec3 r;
  // density at t (Akinci walls with rho0) and the non-pressure acceleration (gravity, laminar viscosity)
  std::vector<double> rho(n, 0);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) rho[i] += m.mass * W(dist(x[i], x[j], &r));
    for (const auto& b : xb) rho[i] += rho0 * Vb * W(dist(x[i], b, &r));
  }
  PcisphOracle o;
  o.scale.assign(n, 9.81);
  std::vector<Vec3> a_np(n, g);
  auto laminar = [&](size_t i, const Vec3& rr, double len, const Vec3& vij, double mj, double rhoj) {
    double c = mj * s.fluid.viscosity * (rho[i] + rhoj) / (rho[i] * rhoj) * len * dW(len) /
               (len * len + 0.01 * h * h);
    for (int q = 0; q < 3; ++q) a_np[i][q] += c * vij[q], o.scale[i] += std::abs(c * vij[q]);
  };
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      double len = dist(x[i], x[j], &r);
      if (j != i && len < H) laminar(i, r, len, {v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]}, m.mass, rho[j]);
    }
    for (const auto& b : xb) {
      double len = dist(x[i], b, &r);
      if (len < H) {
        double beta = vksph::test::no_slip_factor(s, m.dimension, x[i], b);
        laminar(i, r, len, {beta * v[i][0], beta * v[i][1], beta * v[i][2]}, rho0 * Vb, rho0);
      }
    }
    if (m.dimension == 2) a_np[i][2] = 0;
  }
  o.delta = oracle_delta(m, dt);
  o.p.assign(n, 0);
  std::vector<Vec3> a_p(n, Vec3{0, 0, 0}), xs(n);
  std::vector<double> rs(n);
  // pcisph.wall_constraint: each wall particle's own predicted density (the walls' share is static)
  // and pressure, p_b += delta (rho*_b - rho0), p_b >= 0, pushing as -m p_b / rho*_b^2 grad W_ib
  const bool wall_constraint = s.pcisph.wall_constraint && s.domain.boundary == BoundaryMode::particles;
  std::vector<double> wall_share(xb.size(), 0.0), pb(xb.size(), 0.0), pb_rho2(xb.size(), 0.0);
  for (size_t b = 0; b < xb.size(); ++b)
    for (const auto& c : xb) wall_share[b] += rho0 * Vb * W(dist(xb[b], c, &r));
  for (int it = 0; it < iterations; ++it) {
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) xs[i][c] = x[i][c] + dt * (v[i][c] + dt * (a_np[i][c] + a_p[i][c]));
    for (size_t i = 0; i < n; ++i) {
      rs[i] = 0;
      for (size_t j = 0; j < n; ++j) rs[i] += m.mass * W(dist(xs[i], xs[j], &r));
      for (const auto& b : xb) rs[i] += rho0 * Vb * W(dist(xs[i], b, &r));
      o.p[i] = std::max(o.p[i] + o.delta * (rs[i] - rho0), 0.0);
    }
    if (wall_constraint)
      for (size_t b = 0; b < xb.size(); ++b) {
        double rb = wall_share[b];
        for (size_t j = 0; j < n; ++j) rb += m.mass * W(dist(xb[b], xs[j], &r));
        pb[b] = std::max(pb[b] + o.delta * (rb - rho0), 0.0);
        pb_rho2[b] = pb[b] / (rb * rb);
      }
    for (size_t i = 0; i < n; ++i) {
      a_p[i] = {0, 0, 0};
      for (size_t j = 0; j < n; ++j) {
        double len = dist(x[i], x[j], &r);
        if (j == i || len >= H) continue;
        Vec3 gw = grad(r, len);
        double c = -m.mass * (o.p[i] / (rs[i] * rs[i]) + o.p[j] / (rs[j] * rs[j]));
        for (int q = 0; q < 3; ++q) a_p[i][q] += c * gw[q];
      }
      for (size_t b = 0; b < xb.size(); ++b) {
        double len = dist(x[i], xb[b], &r);
        if (len >= H) continue;
        Vec3 gw = grad(r, len);
        // Akinci et al. 2012 eq. 10: the wall's single term -psi p_i / rho_i^2 grad W, and the wall
        // particle's own pressure
        double c = -rho0 * Vb * o.p[i] / (rs[i] * rs[i]) - m.mass * pb_rho2[b];
        for (int q = 0; q < 3; ++q) a_p[i][q] += c * gw[q];
      }
      if (m.dimension == 2) a_p[i][2] = 0;
    }
  }
  o.x = x;
  o.v = v;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      o.v[i][c] = v[i][c] + dt * (a_np[i][c] + a_p[i][c]);
      o.x[i][c] = x[i][c] + dt * o.v[i][c];
      o.scale[i] += std::abs(a_p[i][c]);
    }
  }
  return o;
}

ParticleSet compressed_cloud(const Model& m, uint32_t seed, double squeeze = 0.97, double jitter = 0.2) {
  const int dim = m.dimension;
  ParticleSet ps = make_fluid(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3 c{0.05, 0.125, dim == 3 ? -0.125 : 0.0};
  for (auto& p : ps.position)
    for (int a = 0; a < dim; ++a) p[a] = c[a] + squeeze * (p[a] - c[a]) + jitter * m.spacing * u(rng);
  for (auto& v : ps.velocity)
    for (int a = 0; a < dim; ++a) v[a] = 0.5 * u(rng);
  return ps;
}

}  // namespace

class PcisphLoop : public GpuTest, public ::testing::WithParamInterface<std::tuple<int, Kernel, Precision, int>> {};

TEST_P(PcisphLoop, IterationsMatchBruteForce) {
  auto [dim, kernel, prec, iterations] = GetParam();
  Scene s = pcisph_scene(dim, kernel, prec, iterations);
  Model m = make_model(s);
  ASSERT_GT(pcisph_delta(m), 0);
  EXPECT_NEAR(pcisph_delta(m), oracle_delta(m, 1.0), 1e-12 * oracle_delta(m, 1.0)) << "eq. 8";
  ParticleSet ps = compressed_cloud(m, 7 * dim + int(kernel));
  Simulation sim(ctx(), m, false, &ps);
  sim.initialize();
  std::vector<Vec3> xb;
  io::Frame bf = sim.boundary_frame();
  for (size_t i = 0; i < bf.count(); ++i) xb.push_back({bf.points[3 * i], bf.points[3 * i + 1], bf.points[3 * i + 2]});
  ASSERT_GT(xb.size(), 0u);
  const double dt = s.time_step.dt;
  sim.step(dt);
  EXPECT_EQ(sim.stats().solver.iterations, iterations);
  EXPECT_TRUE(sim.stats().solver.failed) << "eta 1e-9 cannot be met";
  PcisphOracle o = oracle(m, ps.position, ps.velocity, xb, dt, iterations);
  io::Frame f = sim.frame(1);
  const auto& p = vksph::test::point_array(f, "pressure").real;
  const auto& vel = vksph::test::point_array(f, "velocity").real;
  const double pmax = *std::max_element(o.p.begin(), o.p.end());
  ASSERT_GT(pmax, 0) << "the compressed cloud must build pressure, or the test checks nothing";
  const double tol = prec == Precision::float64 ? 1e-10 : 3e-5 * iterations;
  double worst_p = 0, worst_v = 0, worst_x = 0;
  for (size_t i = 0; i < ps.size(); ++i) {
    worst_p = std::max(worst_p, std::abs(p[i] - o.p[i]) / pmax);
    for (int a = 0; a < 3; ++a) {
      worst_v = std::max(worst_v, std::abs(vel[3 * i + a] - o.v[i][a]) / (dt * o.scale[i]));
      worst_x = std::max(worst_x, std::abs(f.points[3 * i + a] - o.x[i][a]) / (dt * dt * o.scale[i] + 1e-7));
    }
  }
  EXPECT_LT(worst_p, tol) << "pressure after " << iterations << " iterations";
  EXPECT_LT(worst_v, 5 * tol) << "velocity";
  EXPECT_LT(worst_x, 50 * tol) << "position";
}

INSTANTIATE_TEST_SUITE_P(Models, PcisphLoop,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(Kernel::cubic_spline, Kernel::wendland_c2),
                                            ::testing::Values(Precision::float32, Precision::float64),
                                            ::testing::Values(1, 3)));

// Delta checked physically (eq. 8 is derived so that one pressure correction cancels a particle's
// density error when its neighbours answer with the same pressure). On a periodic lattice without
// walls and at rest (no gravity, no viscosity pass) one iteration is a linear map of the density
// error, diagonal in the lattice's Fourier modes: a pressure mode p_j = P e^{i k.x_j} moves the
// particles by dt^2 a = -dt^2 (m / rho^2) sum_j (p_i + p_j) grad W_ij and changes the density by
// -dt^2 (m / rho)^2 |S(k)|^2 P, S(k) = sum_j sin(k.r_ij) grad W_ij, so with P = delta rho_err the
// error left is (1 - f(k)) of the start, f(k) = |S(k)|^2 / (2 sum_j |grad W_ij|^2). f is largest,
// close to 1, at the particle scale (a wavelength of 4 spacings: cubic spline 0.987, Wendland C2
// 0.909 at support 2) and small for long waves, which the loop's further iterations remove.
// 1. A uniformly compressed lattice (spacing x 0.99, the periodic box shrunk with it) cannot expand:
//    the box fixes its volume and a uniform pressure has no gradient (sum_j grad W_ij = 0), so one
//    iteration must leave the density as it is.
// 2. A compression mode of 4 spacings along x (a displacement wave of 1e-3 spacings) on the rest
//    lattice and on the compressed one: after one iteration the mode's density error must be below
//    20 % of its start (the prediction above: 1.3 % and 9.1 %; on the rest lattice within 0.03 of it).
TEST_F(GpuTest, PcisphDeltaRemovesAParticleScaleCompressionInOneIteration) {
  const int N = 16;  // particles along each axis; 4 wavelengths of 4 spacings
  const double dx = 0.02, dt = 1e-3;
  for (Precision prec : {Precision::float32, Precision::float64})
    for (Kernel kernel : {Kernel::cubic_spline, Kernel::wendland_c2})
      for (double scale : {1.0, 0.99})
        for (double wave : {0.0, 1e-3}) {
          const double sp = scale * dx, k = 2 * std::numbers::pi / (4 * sp), len = N * sp;
          Scene s = pcisph_scene(2, kernel, prec, 1);
          s.simulation.gravity = {0, 0, 0};
          s.fluid.viscosity_model = ViscosityModel::artificial;
          s.fluid.artificial_alpha = 0;
          s.fluid.spacing = dx;
          s.domain.min = {0, 0, 0};
          s.domain.max = {len, len, 0};
          s.domain.periodic = {true, true, false};
          s.fluid.boxes[0].min = s.domain.min;
          s.fluid.boxes[0].max = s.domain.max;
          s.time_step.dt = dt;
          Model m = make_model(s);
          ASSERT_FALSE(m.viscosity_pass);
          ParticleSet ps;
          std::vector<double> c, sn;  // the mode's basis at the lattice points
          for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) {
              double x = (i + 0.5) * sp, y = (j + 0.5) * sp;
              c.push_back(std::cos(k * x)), sn.push_back(std::sin(k * x));
              ps.position.push_back({x + wave * sp * std::sin(k * x), y, 0});
              ps.velocity.push_back({0, 0, 0});
            }
          Simulation sim(ctx(), m, false, &ps);
          sim.initialize();
          ASSERT_EQ(sim.boundary_frame().count(), 0u) << "periodic box: no walls";
          auto density = [&](const io::Frame& f) { return vksph::test::point_array(f, "density").real; };
          std::vector<double> before = density(sim.frame(0));
          sim.step(dt);
          EXPECT_EQ(sim.stats().solver.iterations, 1);
          io::Frame f1 = sim.frame(1);
          std::vector<double> after = density(f1);
          const double rho0 = s.fluid.rest_density;
          auto mean = [](const std::vector<double>& v) {
            double sum = 0;
            for (double x : v) sum += x;
            return sum / double(v.size());
          };
          // amplitude of the mode cos, sin(k x) in rho - mean(rho)
          auto mode = [&](const std::vector<double>& rho) {
            double mu = mean(rho), ac = 0, as = 0, nc = 0, ns = 0;
            for (size_t i = 0; i < rho.size(); ++i)
              ac += (rho[i] - mu) * c[i], as += (rho[i] - mu) * sn[i], nc += c[i] * c[i], ns += sn[i] * sn[i];
            return std::hypot(ac / nc, as / ns);
          };
          const char* kname = kernel == Kernel::cubic_spline ? "cubic spline" : "Wendland C2";
          const char* pname = prec == Precision::float64 ? "float64" : "float32";
          const double tol_rho = prec == Precision::float64 ? 1e-9 : 1e-5;
          if (wave == 0) {
            double moved = 0, changed = 0;
            for (size_t i = 0; i < ps.size(); ++i) {
              changed = std::max(changed, std::abs(after[i] - before[i]) / rho0);
              for (int a = 0; a < 2; ++a) moved = std::max(moved, std::abs(f1.points[3 * i + a] - ps.position[i][a]));
            }
            std::printf("%s %s lattice x %.2f: compression %.3f %% before and %.3f %% after one iteration, "
                        "largest move %.2g spacings\n", pname, kname, scale, 100 * (mean(before) / rho0 - 1),
                        100 * (mean(after) / rho0 - 1), moved / dx);
            if (scale < 1) EXPECT_GT(mean(before) / rho0 - 1, 0.015) << "the lattice is compressed";
            EXPECT_LT(changed, tol_rho) << kname << ": a uniform compression in a closed periodic box stays";
            EXPECT_LT(moved, 10 * tol_rho * dx);
            continue;
          }
          // the linear prediction on this lattice, from the paper's kernel (rest lattice: exact)
          double g2 = 0, S = 0;
          for (int j = -3; j <= 3; ++j)
            for (int i = -3; i <= 3; ++i) {
              double r = dx * std::hypot(i, j);
              if (r <= 0 || r >= m.support) continue;
              double w = vksph::test::paper_dw(kernel, 2, m.support, r);
              g2 += w * w;
              S += std::sin(k * i * dx) * w * i * dx / r;
            }
          const double predicted = 1 - S * S / (2 * g2);
          const double left = mode(after) / mode(before);
          std::printf("%s %s lattice x %.2f, mode of 4 spacings: density error amplitude %.4g -> %.4g kg/m^3, "
                      "%.1f %% left after one iteration (linear prediction on the rest lattice %.1f %%)\n", pname,
                      kname, scale, mode(before), mode(after), 100 * left, 100 * predicted);
          EXPECT_GT(mode(before), 0.5) << "the wave compresses the lattice by ~0.1 %, or the test checks nothing";
          EXPECT_LT(left, 0.2) << kname << " x " << scale << ": one iteration leaves too much of the compression";
          if (scale == 1.0) EXPECT_NEAR(left, predicted, 0.03) << kname;
        }
}

// The exit test on the device: at least min_iterations, stops once the error is below eta, and
// stops at max_iterations (flagged) when eta cannot be reached.
TEST_F(GpuTest, PcisphLoopStopsAtEtaOrAtTheIterationCap) {
  Scene s = pcisph_scene(2, Kernel::cubic_spline, Precision::float32, 1);
  s.pcisph.min_iterations = 2;
  s.pcisph.max_iterations = 40;
  s.pcisph.max_density_error = 0.5;  // met at once
  {
    Model m = make_model(s);
    ParticleSet ps = compressed_cloud(m, 1);
    Simulation sim(ctx(), m, false, &ps);
    sim.initialize();
    sim.step(2e-3);
    EXPECT_EQ(sim.stats().solver.iterations, 2) << "min_iterations";
    EXPECT_FALSE(sim.stats().solver.failed);
  }
  s.pcisph.max_density_error = 0.005;
  {
    Model m = make_model(s);
    ParticleSet ps = compressed_cloud(m, 1, 0.995, 0.02);
    Simulation sim(ctx(), m, false, &ps);
    sim.initialize();
    sim.step(2e-3);
    int it = sim.stats().solver.iterations;
    EXPECT_GT(it, 2);
    EXPECT_LT(it, 40);
    EXPECT_LE(sim.stats().solver.max_error, 0.005);
    EXPECT_FALSE(sim.stats().solver.failed);
  }
  s.pcisph.max_density_error = 1e-7;
  s.pcisph.max_iterations = 9;  // not a multiple of the batch size
  {
    Model m = make_model(s);
    ParticleSet ps = compressed_cloud(m, 1);
    Simulation sim(ctx(), m, false, &ps);
    sim.initialize();
    sim.step(2e-3);
    EXPECT_EQ(sim.stats().solver.iterations, 9);
    EXPECT_TRUE(sim.stats().solver.failed);
    EXPECT_GT(sim.stats().solver.max_error, 1e-7);
  }
}

TEST_F(GpuTest, PcisphRunsAreBitwiseRepeatableInBothPrecisions) {
  for (Precision prec : {Precision::float32, Precision::float64}) {
    Scene s = pcisph_scene(2, Kernel::cubic_spline, prec, 1);
    s.pcisph.min_iterations = 3;
    s.pcisph.max_iterations = 50;
    s.pcisph.max_density_error = 0.01;
    s.time_step.mode = TimeStepMode::adaptive;
    s.time_step.dt = 2e-3;
    Model m = make_model(s);
    auto run = [&] {
      ParticleSet ps = compressed_cloud(m, 5);
      Simulation sim(ctx(), m, false, &ps);
      sim.initialize();
      for (int k = 0; k < 20; ++k) sim.step(sim.next_dt().dt);
      return sim.frame(0);
    };
    io::Frame a = run(), b = run();
    ASSERT_EQ(a.points.size(), b.points.size());
    EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(double)));
    for (size_t k = 0; k < a.arrays.size(); ++k)
      EXPECT_EQ(a.arrays[k].real, b.arrays[k].real) << a.arrays[k].name;
  }
}

// Issue #16 item 1: PCISPH does not gain energy in the inviscid closed box of test_wcsph.cpp (a
// 0.1 x 0.2 m column collapsing in a 0.3 x 0.3 m box, dx 0.01, no viscosity pass, to 0.6 s). PCISPH
// starts at rest density (no elastic store), so kinetic + gravitational energy may exceed its start
// only by 0.5 % (the impacts' integration error). Measured with the mirrored wall pressure
// p_b = p_i - rho_i g.r: 19.6 J -> 1 231 J, stopped by the guard at t = 0.61 s (VALIDATION.md).
TEST_F(GpuTest, PcisphEnergyDoesNotRiseInAnInviscidClosedBox) {
  vksph::test::expect_no_energy_gain_in_the_inviscid_box(ctx(), "pcisph");
}

TEST(PcisphPlan, BuffersAndPassesExistOnlyForPcisph) {
  Scene s = pcisph_scene(3, Kernel::cubic_spline, Precision::float32, 3);
  auto has = [](const Plan& p, const std::string& name) {
    for (const auto& b : p.buffers)
      if (b.name == name) return true;
    return false;
  };
  auto passes = [](const Plan& p) {
    std::string all;
    for (const auto& x : p.step_passes) all += x + " ";
    return all;
  };
  Plan pc = make_plan(make_model(s), 1000, 100, 64);
  EXPECT_TRUE(has(pc, "predicted_position"));
  EXPECT_TRUE(has(pc, "pressure_accel"));
  EXPECT_NE(passes(pc).find("pcisph_correct_pressure"), std::string::npos);
  s.simulation.solver = solver_id("wcsph");
  Plan wc = make_plan(make_model(s), 1000, 100, 64);
  // the wall's own pressure field is WCSPH's, and only with wall particles
  EXPECT_NE(passes(wc).find("compute_wall_pressure"), std::string::npos);
  EXPECT_TRUE(has(wc, "boundary_rest_fluid") && has(wc, "boundary_pressure"));
  EXPECT_EQ(passes(pc).find("compute_wall_pressure"), std::string::npos);
  EXPECT_FALSE(has(pc, "boundary_rest_fluid"));
  EXPECT_EQ(passes(make_plan(make_model(s), 1000, 0, 64)).find("compute_wall_pressure"), std::string::npos)
      << "no wall particles, no wall pass";
  EXPECT_FALSE(has(wc, "predicted_position"));
  EXPECT_FALSE(has(wc, "pressure_accel"));
  EXPECT_EQ(passes(wc).find("pcisph"), std::string::npos);
  EXPECT_NEAR(pc.fluid_bytes_per_particle() - wc.fluid_bytes_per_particle(), 32.0, 1e-9) << "two real4 per particle";
  // issue #10's target is the grid's memory; the step's neighbour lists (on by default, issue #20)
  // add 56 slots and two counts per particle in 3D, paid for by 2.5x faster PCISPH steps
  // (docs/BENCHMARKS.md, "Neighbour lists")
  Scene grid_only = s;
  grid_only.simulation.solver = solver_id("pcisph");
  grid_only.simulation.neighbour_lists = NeighbourLists::off;
  Plan pg = make_plan(make_model(grid_only), 1000, 100, 64);
  EXPECT_LE(pg.fluid_bytes_per_particle(), 192.0) << "issue #10 memory target for PCISPH float32";
  EXPECT_NEAR(pc.fluid_bytes_per_particle() - pg.fluid_bytes_per_particle(), 4.0 * 56 + 8, 1e-9)
      << "the lists' slots and counts";
}

// The guard: a loop that keeps ending above eta warns once, then stops the run after
// pcisph.max_failed_steps consecutive steps with exit 1, keeping the frames written so far.
TEST(PcisphCli, PersistentFailureToConvergeStopsTheRunCleanly) {
  const std::string dir = vksph::test::temp_dir("pcisph_guard");
  auto r = vksph::test::run_cli("run " + vksph::test::source_path("tests/scenes/tiny_2d.toml") + " -o " + dir +
                                " --set simulation.solver=pcisph --set pcisph.max_density_error=1e-7"
                                " --set pcisph.min_iterations=1 --set pcisph.max_iterations=2"
                                " --set pcisph.max_failed_steps=30 --set simulation.end_time=1.0");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("pcisph.max_failed_steps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at step 30"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("particle "), std::string::npos) << r.output;
  size_t warn = r.output.find("warned once");
  ASSERT_NE(warn, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warned once", warn + 1), std::string::npos) << "warned twice";
  EXPECT_TRUE(std::filesystem::exists(dir + "/particles/frame_000000.vtu"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/particles.pvd"));
}
