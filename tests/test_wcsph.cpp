// engine/simulation (WCSPH passes): GPU density, pressure and forces against a brute-force
// double-precision CPU oracle; kernel normalisation; conservation.
#include <algorithm>
#include <cmath>
#include <random>

#include "engine/kernels.h"
#include "engine/simulation.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

Scene cloud_scene(int dim, Kernel k, ViscosityModel vm, Precision prec) {
  Scene s;
  s.source = "oracle";
  s.simulation.dimension = dim;
  s.simulation.kernel = k;
  s.simulation.precision = prec;
  s.simulation.gravity = {0.3, -9.81, dim == 3 ? 0.1 : 0.0};
  s.fluid.spacing = 0.05;
  s.fluid.support = 2.0;
  s.fluid.speed_of_sound = 20;
  s.fluid.viscosity_model = vm;
  s.fluid.viscosity = vm == ViscosityModel::artificial ? 0.0 : 1e-2;
  s.fluid.artificial_alpha = vm == ViscosityModel::artificial ? 0.1 : 0.0;
  s.domain.min = {-0.2, -0.1, dim == 3 ? -0.3 : 0.0};
  s.domain.max = {0.3, 0.35, dim == 3 ? 0.05 : 0.0};
  FluidBox b;
  b.min = s.domain.min;
  b.max = s.domain.max;
  s.fluid.boxes.push_back(b);
  s.output.fields = {"acceleration"};
  return s;
}

struct Oracle {
  std::vector<double> rho, p;
  std::vector<Vec3> a;
  std::vector<double> scale;  // sum_j |f_ij|, the force error scale
};

double dist(const Vec3& x, const Vec3& y, Vec3* r) {
  for (int c = 0; c < 3; ++c) (*r)[c] = x[c] - y[c];
  return std::sqrt((*r)[0] * (*r)[0] + (*r)[1] * (*r)[1] + (*r)[2] * (*r)[2]);
}

// DESIGN.md §2 compute_density / compute_forces, written out plainly in double precision.
Oracle oracle(const Model& m, const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<Vec3>& xb) {
  const Scene& s = m.scene;
  const Kernel k = s.simulation.kernel;
  const auto& kc = m.kernel;
  const double H = m.support, h = H / 2, rho0 = s.fluid.rest_density;
  const size_t n = x.size();
  Oracle o;
  o.rho.assign(n, 0);
  o.p.assign(n, 0);
  o.a.assign(n, Vec3{0, 0, 0});
  o.scale.assign(n, 0);
  Vec3 r;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) o.rho[i] += m.mass * kernel_w(k, kc, dist(x[i], x[j], &r));
    // walls: fluid mirrored at the particle's own compression, within [rho0, 1.01 rho0]
    double wall = 0;
    for (const auto& b : xb) wall += m.boundary_volume * kernel_w(k, kc, dist(x[i], b, &r));
    double mirrored = s.simulation.solver == Solver::wcsph && wall < 0.75 ? std::clamp(o.rho[i] / (1 - wall), rho0, 1.01 * rho0) : rho0;
    o.rho[i] += mirrored * wall;
    double pr = s.fluid.eos == Eos::tait ? m.eos_stiffness * (std::pow(o.rho[i] / rho0, 7) - 1)
                                         : m.eos_stiffness * (o.rho[i] - rho0);
    o.p[i] = m.clamp_pressure ? std::max(pr, 0.0) : pr;
  }
  auto grad = [&](const Vec3& rr, double len) {
    Vec3 g{0, 0, 0};
    if (len > 0)
      for (int c = 0; c < 3; ++c) g[c] = kernel_dw(k, kc, len) / len * rr[c];
    return g;
  };
  for (size_t i = 0; i < n; ++i) {
    Vec3 acc = s.simulation.gravity;
    double scale = 0;
    auto add = [&](const Vec3& f) {
      for (int c = 0; c < 3; ++c) acc[c] += f[c];
      scale += std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    };
    auto visc = [&](const Vec3& rr, double len, const Vec3& vij, double mj, double rhoj) {
      Vec3 f{0, 0, 0};
      double eta2 = 0.01 * h * h;
      switch (s.fluid.viscosity_model) {
        case ViscosityModel::laminar: {
          double c = mj * s.fluid.viscosity * (o.rho[i] + rhoj) / (o.rho[i] * rhoj) * len * kernel_dw(k, kc, len) /
                     (len * len + eta2);
          for (int q = 0; q < 3; ++q) f[q] = c * vij[q];
          break;
        }
        case ViscosityModel::artificial: {
          double vr = vij[0] * rr[0] + vij[1] * rr[1] + vij[2] * rr[2];
          if (vr < 0) {
            double mu = h * vr / (len * len + eta2);
            double pi_ij = -s.fluid.artificial_alpha * m.speed_of_sound * mu / (0.5 * (o.rho[i] + rhoj));
            Vec3 g = grad(rr, len);
            for (int q = 0; q < 3; ++q) f[q] = -mj * pi_ij * g[q];
          }
          break;
        }
        case ViscosityModel::muller2003:
          for (int q = 0; q < 3; ++q) f[q] = -s.fluid.viscosity * mj / rhoj * vij[q] * kernel_lap_visc(kc, len);
          break;
      }
      return f;
    };
    for (size_t j = 0; j < n; ++j) {
      double len = dist(x[i], x[j], &r);
      if (j == i || len >= H) continue;
      Vec3 g = grad(r, len);
      double c = -m.mass * (o.p[i] / (o.rho[i] * o.rho[i]) + o.p[j] / (o.rho[j] * o.rho[j]));
      add({c * g[0], c * g[1], c * g[2]});
      Vec3 vij{v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]};
      add(visc(r, len, vij, m.mass, o.rho[j]));
    }
    for (const auto& b : xb) {
      double len = dist(x[i], b, &r);
      if (len >= H) continue;
      Vec3 g = grad(r, len);
      // mirrored pressure extrapolated hydrostatically: p_b = p_i + rho_i g . (x_b - x_i)
      const double psi = rho0 * m.boundary_volume;
      const Vec3& gv = s.simulation.gravity;
      double pb = o.p[i] - o.rho[i] * (gv[0] * r[0] + gv[1] * r[1] + gv[2] * r[2]);
      if (m.clamp_pressure) pb = std::max(pb, 0.0);
      double c = -psi * (o.p[i] + pb) / (o.rho[i] * o.rho[i]);
      add({c * g[0], c * g[1], c * g[2]});
      if (s.fluid.viscosity_model != ViscosityModel::artificial) {
        double beta = vksph::test::no_slip_factor(s, m.dimension, x[i], b);
        add(visc(r, len, {beta * v[i][0], beta * v[i][1], beta * v[i][2]}, psi, rho0));
      }
    }
    if (m.dimension == 2) acc[2] = 0;
    o.a[i] = acc;
    o.scale[i] = scale + 9.81;
  }
  return o;
}

}  // namespace

class WcsphOracle : public GpuTest,
                    public ::testing::WithParamInterface<std::tuple<int, Kernel, ViscosityModel, Precision>> {};

TEST_P(WcsphOracle, DensityPressureAndForcesMatchBruteForce) {
  auto [dim, kernel, visc, prec] = GetParam();
  Scene s = cloud_scene(dim, kernel, visc, prec);
  Model m = make_model(s);
  // A jittered lattice compressed by 3 % (so pressures are non-zero), random velocities.
  ParticleSet ps = make_fluid(m);
  std::mt19937 rng(dim * 100 + int(kernel) * 10 + int(visc));
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3 c{0.05, 0.125, dim == 3 ? -0.125 : 0.0};
  for (auto& p : ps.position)
    for (int a = 0; a < dim; ++a) p[a] = c[a] + 0.97 * (p[a] - c[a]) + 0.2 * s.fluid.spacing * u(rng);
  for (auto& v : ps.velocity)
    for (int a = 0; a < dim; ++a) v[a] = 0.5 * u(rng);
  Simulation sim(ctx(), m, false, &ps);
  sim.initialize();
  io::Frame f = sim.frame(0);
  std::vector<Vec3> xb;
  io::Frame bf = sim.boundary_frame();
  for (size_t i = 0; i < bf.count(); ++i) xb.push_back({bf.points[3 * i], bf.points[3 * i + 1], bf.points[3 * i + 2]});
  ASSERT_GT(xb.size(), 0u);
  Oracle o = oracle(m, ps.position, ps.velocity, xb);
  const auto& rho = vksph::test::point_array(f, "density").real;
  const auto& p = vksph::test::point_array(f, "pressure").real;
  const auto& acc = vksph::test::point_array(f, "acceleration").real;
  const double tol = prec == Precision::float64 ? 1e-11 : 2e-5;
  double worst_rho = 0, worst_a = 0, worst_p = 0;
  for (size_t i = 0; i < ps.size(); ++i) {
    worst_rho = std::max(worst_rho, std::abs(rho[i] - o.rho[i]) / o.rho[i]);
    double pscale = m.eos_stiffness * 7 * std::max(1.0, o.rho[i] / s.fluid.rest_density);
    worst_p = std::max(worst_p, std::abs(p[i] - o.p[i]) / pscale);
    for (int a = 0; a < 3; ++a) worst_a = std::max(worst_a, std::abs(acc[3 * i + a] - o.a[i][a]) / o.scale[i]);
  }
  EXPECT_LT(worst_rho, tol) << "density";
  EXPECT_LT(worst_p, tol) << "pressure";
  EXPECT_LT(worst_a, 5 * tol) << "acceleration";
  double max_p = *std::max_element(o.p.begin(), o.p.end());
  EXPECT_GT(max_p, 0) << "the compressed cloud must have pressure, or the test checks nothing";
}

INSTANTIATE_TEST_SUITE_P(
    Models, WcsphOracle,
    ::testing::Combine(::testing::Values(2, 3),
                       ::testing::Values(Kernel::cubic_spline, Kernel::wendland_c2, Kernel::muller2003),
                       ::testing::Values(ViscosityModel::laminar, ViscosityModel::artificial, ViscosityModel::muller2003),
                       ::testing::Values(Precision::float32, Precision::float64)));

class KernelNormalisation : public ::testing::TestWithParam<std::tuple<int, Kernel>> {};

TEST_P(KernelNormalisation, LatticeSumsAreOneGradientsCancelSupportIsCompact) {
  auto [dim, k] = GetParam();
  const double dx = 0.01;
  // finer lattice than the particles: a quadrature of the kernel's integral
  for (double support_in_dx : {2.0, 3.0}) {
    KernelConstants c = kernel_constants(k, dim, support_in_dx * dx);
    double q = dx / 8, sum = 0, gsum[3] = {0, 0, 0};
    int n = int(std::ceil(c.support / q)) + 1;
    for (int z = (dim == 3 ? -n : 0); z <= (dim == 3 ? n : 0); ++z)
      for (int y = -n; y <= n; ++y)
        for (int x = -n; x <= n; ++x) {
          double r = q * std::sqrt(double(x * x + y * y + z * z));
          double w = kernel_w(k, c, r);
          ASSERT_GE(w, 0.0);
          if (r >= c.support) ASSERT_EQ(w, 0.0);
          sum += w * std::pow(q, dim);
          if (r > 0) {
            double g = kernel_dw(k, c, r) / r;
            gsum[0] += g * x * q * std::pow(q, dim);
            gsum[1] += g * y * q * std::pow(q, dim);
            gsum[2] += g * z * q * std::pow(q, dim);
          }
        }
    EXPECT_NEAR(sum, 1.0, 0.01) << "integral of W";
    for (double g : gsum) EXPECT_NEAR(g, 0.0, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(All, KernelNormalisation,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(Kernel::cubic_spline, Kernel::wendland_c2,
                                                              Kernel::muller2003)));

TEST_F(GpuTest, MomentumIsConservedInAPeriodicBoxWithoutGravity) {
  for (int dim : {2, 3}) {
    Scene s = cloud_scene(dim, Kernel::cubic_spline, ViscosityModel::laminar, Precision::float64);
    s.simulation.gravity = {0, 0, 0};
    s.domain.periodic = {true, true, dim == 3};
    s.domain.min = {0, 0, 0};
    s.domain.max = {0.4, 0.4, dim == 3 ? 0.4 : 0.0};
    s.fluid.boxes[0].min = s.domain.min;
    s.fluid.boxes[0].max = s.domain.max;
    s.fluid.jitter = 0.2;
    s.fluid.boxes[0].velocity = {0.3, -0.1, 0.0};
    Model m = make_model(s);
    ParticleSet ps = make_fluid(m);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (auto& v : ps.velocity)
      for (int a = 0; a < dim; ++a) v[a] += u(rng);
    Simulation sim(ctx(), m, false, &ps);
    sim.initialize();
    auto momentum = [&] {
      io::Frame f = sim.frame(0);
      const auto& v = vksph::test::point_array(f, "velocity").real;
      Vec3 P{0, 0, 0};
      for (size_t i = 0; i < f.count(); ++i)
        for (int a = 0; a < 3; ++a) P[a] += m.mass * v[3 * i + a];
      return P;
    };
    Vec3 p0 = momentum();
    double scale = 0;
    {
      io::Frame f = sim.frame(0);
      for (double x : vksph::test::point_array(f, "velocity").real) scale += m.mass * std::abs(x);
    }
    for (int k = 0; k < 50; ++k) sim.step(sim.next_dt().dt);
    Vec3 p1 = momentum();
    for (int a = 0; a < dim; ++a) EXPECT_NEAR(p1[a], p0[a], 1e-10 * scale) << "dim " << dim << " axis " << a;
  }
}
