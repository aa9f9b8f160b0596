// engine/simulation (WCSPH passes): GPU density, pressure and forces against a brute-force
// double-precision CPU oracle (the papers' kernels, tests/support/paper_kernels.h, and the wall's
// rest-fluid share summed here over the rest lattice); kernel normalisation; conservation.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "engine/particles.h"
#include "engine/simulation.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/paper_kernels.h"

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
  int walls_pressed = 0;      // wall particles with p_b > 0
};

double dist(const Vec3& x, const Vec3& y, Vec3* r) {
  for (int c = 0; c < 3; ++c) (*r)[c] = x[c] - y[c];
  return std::sqrt((*r)[0] * (*r)[0] + (*r)[1] * (*r)[1] + (*r)[2] * (*r)[2]);
}

// The rest lattice of the whole domain, x_l = min + (i + 1/2) dx, outside the obstacles (a point on an
// obstacle's face counts as inside), with its images one period away along every periodic axis.
std::vector<Vec3> rest_lattice(const Scene& s, int dim) {
  const double dx = s.fluid.spacing;
  int n[3] = {1, 1, 1};
  for (int a = 0; a < dim; ++a) n[a] = int(std::floor((s.domain.max[a] - s.domain.min[a]) / dx + 1e-6));
  std::vector<Vec3> out;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const int idx[3] = {i, j, k};
        Vec3 p{0, 0, 0};
        for (int a = 0; a < dim; ++a) p[a] = s.domain.min[a] + (idx[a] + 0.5) * dx;
        bool in_obstacle = false;
        for (const auto& ob : s.obstacles) {
          bool in = true;
          for (int a = 0; a < dim; ++a) in = in && p[a] >= ob.min[a] && p[a] <= ob.max[a];
          in_obstacle = in_obstacle || in;
        }
        if (in_obstacle) continue;
        for (int ix = -1; ix <= 1; ++ix)
          for (int iy = -1; iy <= 1; ++iy)
            for (int iz = -1; iz <= 1; ++iz) {
              const int img[3] = {ix, iy, iz};
              Vec3 q = p;
              bool ok = true;
              for (int a = 0; a < 3; ++a) {
                if (img[a] == 0) continue;
                ok = ok && a < dim && s.domain.periodic[a];
                q[a] += img[a] * (s.domain.max[a] - s.domain.min[a]);
              }
              if (ok) out.push_back(q);
            }
      }
  return out;
}

// What fluid at rest puts around a wall particle: phi_b = sum_l (m / rho0) W(x_b - x_l) over the rest
// lattice, and head_b = rho0 g . (x_b - xbar), xbar = sum_l W x_l / sum_l W; none (phi = head = 0)
// where phi_b < kWallMinRestShare.
struct RestShare {
  double phi = 0, head = 0;
};
std::vector<RestShare> rest_share(const Model& m, const std::vector<Vec3>& xb) {
  const Scene& s = m.scene;
  const std::vector<Vec3> lattice = rest_lattice(s, m.dimension);
  std::vector<RestShare> out(xb.size());
  Vec3 r;
  for (size_t b = 0; b < xb.size(); ++b) {
    double phi = 0;
    Vec3 centre{0, 0, 0};
    for (const auto& l : lattice) {
      double w = m.mass / s.fluid.rest_density * vksph::test::paper_w(s.simulation.kernel, m.dimension, m.support,
                                                                      dist(xb[b], l, &r));
      phi += w;
      for (int a = 0; a < 3; ++a) centre[a] += w * l[a];
    }
    if (phi < kWallMinRestShare) continue;
    out[b].phi = phi;
    for (int a = 0; a < 3; ++a)
      out[b].head += s.fluid.rest_density * s.simulation.gravity[a] * (xb[b][a] - centre[a] / phi);
  }
  return out;
}

// The densest fluid at rest: the equation of state at rho0 |g| H, H the scene's column height.
double densest_rest_fluid(const Model& m) {
  const Scene& s = m.scene;
  const double rho0 = s.fluid.rest_density, g = std::hypot(s.simulation.gravity[0], s.simulation.gravity[1],
                                                            s.simulation.gravity[2]);
  const double p = rho0 * g * m.fluid_height;
  return s.fluid.eos == Eos::tait ? rho0 * std::pow(1 + 7 * p / (rho0 * m.speed_of_sound * m.speed_of_sound), 1.0 / 7)
                                  : rho0 + p / (m.speed_of_sound * m.speed_of_sound);
}

// DESIGN.md §2 compute_density / compute_forces, written out plainly in double precision.
Oracle oracle(const Model& m, const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<Vec3>& xb) {
  const Scene& s = m.scene;
  const Kernel k = s.simulation.kernel;
  const int d = m.dimension;
  const double H = m.support, h = H / 2, rho0 = s.fluid.rest_density;
  auto W = [&](double len) { return vksph::test::paper_w(k, d, H, len); };
  auto dW = [&](double len) { return vksph::test::paper_dw(k, d, H, len); };
  const size_t n = x.size();
  Oracle o;
  o.rho.assign(n, 0);
  o.p.assign(n, 0);
  o.a.assign(n, Vec3{0, 0, 0});
  o.scale.assign(n, 0);
  Vec3 r;
  // the wall's own density and pressure: rho_b from the fluid around it over its rest share phi_b,
  // p_b = max(EOS(rho_b) + head_b, 0)
  auto eos = [&](double rho) {
    return s.fluid.eos == Eos::tait ? m.eos_stiffness * (std::pow(rho / rho0, 7) - 1) : m.eos_stiffness * (rho - rho0);
  };
  std::vector<RestShare> rest = rest_share(m, xb);
  // beyond the densest rest fluid rho_h the wall's density grows as a fluid particle's in its place
  const double rho_h = densest_rest_fluid(m);
  std::vector<double> wall_rho(xb.size(), rho0), wall_p_rho2(xb.size(), 0.0);
  for (size_t b = 0; b < xb.size(); ++b) {
    if (rest[b].phi <= 0) continue;
    double sum = 0;
    for (size_t j = 0; j < n; ++j) sum += m.mass * W(dist(xb[b], x[j], &r));
    double rho_b = sum / rest[b].phi, slope = 1;
    if (rho_b > rho_h) slope = rest[b].phi, rho_b = rho_h + (sum - rest[b].phi * rho_h);
    double p_b = rho_b > 0 ? std::max(eos(rho_b) + rest[b].head, 0.0) : 0.0;
    wall_rho[b] = rho_b;
    wall_p_rho2[b] = p_b > 0 ? slope * p_b / (rho_b * rho_b) : 0.0;
    o.walls_pressed += p_b > 0;
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) o.rho[i] += m.mass * W(dist(x[i], x[j], &r));
    // walls: fluid at the wall's own density, within [rho0, rho_h]
    for (size_t b = 0; b < xb.size(); ++b)
      o.rho[i] += m.boundary_volume * std::clamp(wall_rho[b], rho0, rho_h) * W(dist(x[i], xb[b], &r));
    double pr = eos(o.rho[i]);
    o.p[i] = m.clamp_pressure ? std::max(pr, 0.0) : pr;
  }
  auto grad = [&](const Vec3& rr, double len) {
    Vec3 g{0, 0, 0};
    if (len > 0)
      for (int c = 0; c < 3; ++c) g[c] = dW(len) / len * rr[c];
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
          double c = mj * s.fluid.viscosity * (o.rho[i] + rhoj) / (o.rho[i] * rhoj) * len * dW(len) /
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
          for (int q = 0; q < 3; ++q) f[q] = -s.fluid.viscosity * mj / rhoj * vij[q] * vksph::test::paper_lap_visc(d, H, len);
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
    for (size_t bi = 0; bi < xb.size(); ++bi) {
      const Vec3& b = xb[bi];
      double len = dist(x[i], b, &r);
      if (len >= H) continue;
      Vec3 g = grad(r, len);
      const double psi = rho0 * m.boundary_volume;
      double c = -psi * (o.p[i] / (o.rho[i] * o.rho[i]) + wall_p_rho2[bi]);
      add({c * g[0], c * g[1], c * g[2]});
      if (s.fluid.viscosity_model != ViscosityModel::artificial) {
        double beta = vksph::test::no_slip_factor(s, m.dimension, x[i], b);
        add(visc(r, len, {beta * v[i][0], beta * v[i][1], beta * v[i][2]}, psi, rho0));
      } else if (s.fluid.artificial_wall_friction && s.fluid.artificial_alpha > 0) {
        // Akinci et al. 2012, eq. 11, the wall at rest (v_ib = v_i) standing in for fluid at rho0:
        // a_i -= psi_b Pi_ib grad W_ib, Pi_ib = -alpha c h min(v_ib . x_ib, 0) / ((|x_ib|^2 + 0.01 h^2) rho_bar)
        double vx = v[i][0] * r[0] + v[i][1] * r[1] + v[i][2] * r[2];
        double pi_ib = -s.fluid.artificial_alpha * m.speed_of_sound * h * std::min(vx, 0.0) /
                       ((len * len + 0.01 * h * h) * 0.5 * (o.rho[i] + rho0));
        add({-psi * pi_ib * g[0], -psi * pi_ib * g[1], -psi * pi_ib * g[2]});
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

void check_against_oracle(int dim, Kernel kernel, ViscosityModel visc, Precision prec, bool wall_friction) {
  Scene s = cloud_scene(dim, kernel, visc, prec);
  s.fluid.artificial_wall_friction = wall_friction;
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
  Simulation sim(vksph::test::gpu_context(), m, false, &ps);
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
  EXPECT_GT(o.walls_pressed, 0) << "some wall particles must carry pressure, or the wall term is untested";
}

TEST_P(WcsphOracle, DensityPressureAndForcesMatchBruteForce) {
  auto [dim, kernel, visc, prec] = GetParam();
  check_against_oracle(dim, kernel, visc, prec, false);
}

// fluid.artificial_wall_friction: the walls in the artificial viscosity (Akinci et al. 2012, eq. 11)
class WcsphOracleWallFriction : public GpuTest, public ::testing::WithParamInterface<std::tuple<int, Kernel, Precision>> {};

TEST_P(WcsphOracleWallFriction, DensityPressureAndForcesMatchBruteForce) {
  auto [dim, kernel, prec] = GetParam();
  check_against_oracle(dim, kernel, ViscosityModel::artificial, prec, true);
}

INSTANTIATE_TEST_SUITE_P(Models, WcsphOracleWallFriction,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(Kernel::cubic_spline, Kernel::wendland_c2),
                                            ::testing::Values(Precision::float32, Precision::float64)));

INSTANTIATE_TEST_SUITE_P(
    Models, WcsphOracle,
    ::testing::Combine(::testing::Values(2, 3),
                       ::testing::Values(Kernel::cubic_spline, Kernel::wendland_c2, Kernel::muller2003),
                       ::testing::Values(ViscosityModel::laminar, ViscosityModel::artificial, ViscosityModel::muller2003),
                       ::testing::Values(Precision::float32, Precision::float64)));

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

// The engine's wall rest-fluid share phi_b and head_b (engine/particles.cpp) against the oracle's
// sum over every lattice point of the domain, with an obstacle and a periodic axis; phi_b is at most
// 1, 0 only out of reach (or only the tail of the kernel reaches); the head pushes up from a floor, is
// zero beside a side wall and negative under a ceiling.
TEST(WallRestFluid, MatchesTheWholeLatticeSum) {
  for (int dim : {2, 3}) {
    Scene s = cloud_scene(dim, Kernel::wendland_c2, ViscosityModel::artificial, Precision::float64);
    s.simulation.gravity = {0, -9.81, 0};
    s.fluid.support = 2.5;
    s.domain.min = {-0.2, -0.1, dim == 3 ? -0.15 : 0.0};
    s.domain.max = {0.3, 0.35, dim == 3 ? 0.25 : 0.0};
    if (dim == 3) s.domain.periodic = {false, false, true};
    ObstacleBox ob;
    ob.min = {0.0, 0.0, s.domain.min[2]};
    ob.max = {0.1, 0.1, s.domain.max[2]};
    s.obstacles.push_back(ob);
    Model m = make_model(s);
    ParticleSet walls = make_boundary(m);
    ASSERT_GT(walls.size(), 0u);
    std::vector<WallRestFluid> rest = boundary_rest_fluid(m, walls.position);
    std::vector<RestShare> want = rest_share(m, walls.position);
    const double dx = m.spacing, rho0 = s.fluid.rest_density;
    int floors = 0, sides = 0, ceilings = 0, zero = 0;
    for (size_t b = 0; b < walls.size(); ++b) {
      const Vec3& x = walls.position[b];
      ASSERT_NEAR(rest[b].phi, want[b].phi, 1e-12) << "wall particle " << b;
      if (want[b].phi > 0) ASSERT_NEAR(rest[b].rho_h, densest_rest_fluid(m), 1e-9 * rho0) << "wall particle " << b;
      ASSERT_LE(rest[b].phi, 1.0 + 1e-9);
      if (want[b].phi == 0) {
        ++zero;
        EXPECT_EQ(rest[b].head, 0.0);
        continue;
      }
      ASSERT_NEAR(rest[b].head, want[b].head, 1e-9 * rho0 * 9.81 * dx) << "wall particle " << b;
      bool in_x = x[0] > s.domain.min[0] + dx && x[0] < s.domain.max[0] - dx && !(x[0] > -dx && x[0] < 0.1 + dx);
      if (x[1] < s.domain.min[1] && in_x) {
        ++floors;
        EXPECT_GT(rest[b].head, 0.5 * rho0 * 9.81 * dx);
      }
      if (x[1] > s.domain.max[1] && in_x) {
        ++ceilings;
        EXPECT_LT(rest[b].head, -0.5 * rho0 * 9.81 * dx);
      }
      if (x[0] < s.domain.min[0] && x[1] > s.domain.min[1] + 2 * dx && x[1] < s.domain.max[1] - 2 * dx) {
        ++sides;
        EXPECT_NEAR(rest[b].head, 0.0, 1e-9 * rho0 * 9.81 * dx);
      }
    }
    EXPECT_GT(floors, 0);
    EXPECT_GT(ceilings, 0);
    EXPECT_GT(sides, 0);
    EXPECT_GT(zero, 0) << "the obstacle core and the outer wall layers are out of reach";
  }
}

// Issue #4: energy does not rise in an inviscid closed box. A 0.1 x 0.2 m column (2D; 3D: 0.1 m
// deep) collapses in a 0.3 x 0.3 m box with no viscosity pass; kinetic + gravitational energy may
// exceed its start only by the column's initial elastic energy (the one store it can draw on) plus
// 0.5 % for the impacts (symplectic Euler's energy error; and the wall's density in the fluid's
// density sum is outside the Lagrangian). Measured: +0.35 % (2D) and +0.12 % (3D) at the peaks; the
// mirrored wall term p_b = p_i + rho_i g.(x_b - x_i) gained 200 % here in 1 s.
TEST_F(GpuTest, EnergyDoesNotRiseInAnInviscidClosedBox) {
  for (int dim : {2, 3}) {
    Scene s;
    s.source = "inviscid box";
    s.simulation.dimension = dim;
    s.fluid.spacing = dim == 2 ? 0.01 : 0.02;
    s.fluid.viscosity_model = ViscosityModel::artificial;
    s.fluid.artificial_alpha = 0.0;
    s.domain.min = {0, 0, 0};
    s.domain.max = {0.3, 0.3, dim == 3 ? 0.1 : 0.0};
    FluidBox b;
    b.min = {0, 0, 0};
    b.max = {0.1, 0.2, dim == 3 ? 0.1 : 0.0};
    s.fluid.boxes.push_back(b);
    Model m = make_model(s);
    ASSERT_FALSE(m.viscosity_pass);
    Simulation sim(ctx(), m, false);
    sim.initialize();
    const double e0 = sim.stats().kinetic_energy + sim.stats().potential_energy;
    // the column's elastic energy at t = 0, sum m e(rho), e = int_rho0^rho p / rho^2 (Tait, p >= 0)
    double elastic0 = 0;
    {
      const double rho0 = s.fluid.rest_density, B = m.eos_stiffness;
      io::Frame f = sim.frame(0);
      for (double rho : vksph::test::point_array(f, "density").real)
        if (rho > rho0)
          elastic0 += m.mass * B * (std::pow(rho / rho0, 6) / (6 * rho0) + 1 / rho - 7 / (6 * rho0));
    }
    double emax = e0, kmax = 0;
    while (sim.time() < 0.6) {
      sim.step(sim.next_dt().dt);
      ASSERT_EQ(sim.stats().bad_pass, 0u);
      emax = std::max(emax, sim.stats().kinetic_energy + sim.stats().potential_energy);
      kmax = std::max(kmax, sim.stats().kinetic_energy);
    }
    std::printf("inviscid box %dD: E0 %.5g J (+ elastic %.3g J), max E %.5g J (%+.3f %%), max kinetic %.3g J, "
                "%llu steps\n", dim, e0, elastic0, emax, 100 * (emax - e0) / e0, kmax, (unsigned long long)sim.steps());
    EXPECT_GT(kmax, 0.2 * e0) << "the column must collapse, or the test checks nothing";
    EXPECT_GT(elastic0, 0) << "the hydrostatic start compresses the column";
    EXPECT_LE(emax, e0 + elastic0 + 0.005 * e0) << dim << "D: the walls gained energy";
    EXPECT_EQ(sim.stats().lost, 0u);
  }
}

// Issue #16: the wall's pressure continues the fluid's, also at an impact into a corner. A 6 x 6 cm
// block thrown at 2 m/s along the diagonal into the bottom-right corner (c derived from that speed:
// 28 m/s). The wall's term in the pair force, s_b p_b / rho_b^2 (compute_wall_pressure), taken as a
// pressure at rho0, must stay within the fluid's own peak pressure plus the hydrostatic head across
// the wall (rho0 g 2 dx). Measured: with rho_b = S / phi_b unbounded (1/phi_b 6-8x at a flat wall,
// 43x at the corner particle) the wall pushed with 7.0e5 Pa against the fluid's 1.8e5 Pa; with the
// impact's compression counted as in the fluid, 1.7e4 Pa against 1.5e5 Pa.
TEST_F(GpuTest, CornerImpactWallPressureStaysWithinTheFluids) {
  Scene s;
  s.source = "corner impact";
  s.simulation.dimension = 2;
  s.fluid.spacing = 0.01;
  s.fluid.viscosity = 1e-6;
  s.domain.min = {0, 0, 0};
  s.domain.max = {0.2, 0.2, 0};
  FluidBox b;
  b.min = {0.12, 0.04, 0};
  b.max = {0.18, 0.1, 0};
  b.velocity = {std::sqrt(2.0), -std::sqrt(2.0), 0};
  s.fluid.boxes.push_back(b);
  Model m = make_model(s);
  Simulation sim(ctx(), m, false);
  sim.initialize();
  const uint32_t nb = sim.boundary_count();
  const double rho0 = s.fluid.rest_density;
  double wall_peak = 0, fluid_peak = 0;
  while (sim.time() < 0.06) {
    sim.step(sim.next_dt().dt);
    ASSERT_EQ(sim.stats().bad_pass, 0u) << "t = " << sim.time();
    auto wall = sim.fields()["boundary_pressure"].read<float>(2 * nb);
    for (uint32_t k = 0; k < nb; ++k) wall_peak = std::max(wall_peak, double(wall[2 * k + 1]) * rho0 * rho0);
    io::Frame f = sim.frame(0);
    for (double p : vksph::test::point_array(f, "pressure").real) fluid_peak = std::max(fluid_peak, p);
  }
  const double head = rho0 * 9.81 * 2 * s.fluid.spacing;
  std::printf("corner impact: peak wall pressure %.4g Pa, peak fluid pressure %.4g Pa, %llu steps\n", wall_peak,
              fluid_peak, (unsigned long long)sim.steps());
  EXPECT_GT(fluid_peak, 10 * head) << "the block must hit the corner, or the test checks nothing";
  EXPECT_LE(wall_peak, fluid_peak + head);
  EXPECT_EQ(sim.stats().lost, 0u);
}

// Issue #16 item 4: wall friction under artificial viscosity (fluid.artificial_wall_friction).
// Stokes' first problem: a 2D channel, periodic along x, walls at y = 0 and y = 0.15 m, filled with fluid
// moving at U along x, no gravity. Free-slip walls leave it moving; with friction a viscous layer
// grows from each wall: u = U erf(y / (2 sqrt(nu t))), whose momentum deficit per wall,
// D = int (U - u) dy = 2 U sqrt(nu t / pi) (less a constant where the no-slip plane sits between the
// first wall layer and the face), grows as sqrt(t): nu = pi (dD/dsqrt(t) / 2U)^2, independent of
// that offset. Monaghan's Pi_ij applied to every pair has nu = alpha c h / (2 (d + 2)) in the continuum
// limit (Monaghan 2005, sec. 4.6); in a shear flow v_ij . r_ij = du/dy x_ij y_ij is negative for half
// of the pairs (x_ij y_ij < 0), each pair's stress ~ (x_ij y_ij)^2 either way, so the approaching-pair
// switch halves it: nu = alpha c h / (4 (d + 2)) = 0.0625 alpha c h in 2D. That continuum limit needs
// h >> dx; at the default support (2 dx) the lattice sum of Pi_ij itself, for u = y^2 / 2 (so a_x = nu),
// gives 0.0411 alpha c h (0.0823 without the switch): the expectation the measurement is held to.
double lattice_artificial_nu(double alpha, double c, double dx, double H) {
  const double h = H / 2, eta2 = 0.01 * h * h;
  double sum_w = 0, ax = 0;
  const int reach = int(std::ceil(H / dx));
  for (int pass = 0; pass < 2; ++pass)
    for (int i = -reach; i <= reach; ++i)
      for (int j = -reach; j <= reach; ++j) {
        const double x = i * dx, y = j * dx, r = std::hypot(x, y);  // x_j - x_i
        if (r >= H) continue;
        if (pass == 0) { sum_w += vksph::test::paper_w(Kernel::cubic_spline, 2, H, r); continue; }
        if (r == 0) continue;
        const double mass = 1.0 / sum_w;  // rho0 = 1
        const double vr = (0.0 - 0.5 * y * y) * (0.0 - x);  // (u_i - u_j) (x_i - x_j)
        if (vr >= 0) continue;
        const double pi_ij = -alpha * c * h * vr / (r * r + eta2);  // rho_bar = rho0 = 1
        const double grad_x = vksph::test::paper_dw(Kernel::cubic_spline, 2, H, r) * (0.0 - x) / r;
        ax -= mass * pi_ij * grad_x;
      }
  return ax;
}

TEST_F(GpuTest, ArtificialWallFrictionGrowsAStokesLayer) {
  const double U = 1.0, alpha = 0.4, c = 20.0, dx = 0.005, height = 0.15, end = 0.1;
  auto run = [&](bool friction, std::vector<double>* times, std::vector<double>* deficit, double* near_wall) {
    Scene s;
    s.source = "stokes layer";
    s.simulation.dimension = 2;
    s.simulation.gravity = {0, 0, 0};
    s.fluid.spacing = dx;
    s.fluid.speed_of_sound = c;
    s.fluid.viscosity_model = ViscosityModel::artificial;
    s.fluid.artificial_alpha = alpha;
    s.fluid.artificial_wall_friction = friction;
    s.domain.min = {0, 0, 0};
    s.domain.max = {0.03, height, 0};
    s.domain.periodic = {true, false, false};
    FluidBox b;
    b.min = s.domain.min;
    b.max = s.domain.max;
    b.velocity = {U, 0, 0};
    s.fluid.boxes.push_back(b);
    Model m = make_model(s);
    Simulation sim(ctx(), m, false);
    sim.initialize();
    const double width = s.domain.max[0] - s.domain.min[0];
    for (double t_out = 0.02; t_out < end + 1e-9; t_out += 0.02) {
      while (sim.time() < t_out - 1e-12) sim.step(std::min(sim.next_dt().dt, t_out - sim.time()));
      ASSERT_EQ(sim.stats().bad_pass, 0u);
      io::Frame f = sim.frame(0);
      const auto& v = vksph::test::point_array(f, "velocity").real;
      const auto& rho = vksph::test::point_array(f, "density").real;
      double d = 0, first = 0;
      int first_n = 0;
      for (size_t i = 0; i < f.count(); ++i) {
        d += (U - v[3 * i]) * m.mass / rho[i] / width / 2;  // per wall
        double y = f.points[3 * i + 1];
        if (std::min(y, height - y) < dx) first += v[3 * i], ++first_n;
      }
      times->push_back(sim.time());
      deficit->push_back(d);
      *near_wall = first / first_n;
    }
  };
  std::vector<double> t_on, d_on, t_off, d_off;
  double u_on = 0, u_off = 0;
  run(true, &t_on, &d_on, &u_on);
  run(false, &t_off, &d_off, &u_off);
  // least-squares slope of D against sqrt(t)
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = double(t_on.size());
  for (size_t k = 0; k < t_on.size(); ++k) {
    double x = std::sqrt(t_on[k]);
    sx += x, sy += d_on[k], sxx += x * x, sxy += x * d_on[k];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double nu_measured = std::numbers::pi * std::pow(slope / (2 * U), 2);
  const double h = dx;  // support 2 spacings: h = H / 2
  const double nu_continuum = alpha * c * h / (4 * (2 + 2)), nu_expected = lattice_artificial_nu(alpha, c, dx, 2 * dx);
  std::printf("stokes layer: nu measured %.4g m^2/s (lattice sum %.4g, continuum alpha c h / (4 (d+2)) = %.4g); "
              "deficit at t = %.2f s: %.4g m (friction), %.3g m (free-slip); first-row u %.4f / %.6f m/s\n",
              nu_measured, nu_expected, nu_continuum, t_on.back(), d_on.back(), d_off.back(), u_on, u_off);
  EXPECT_NEAR(u_off, U, 5e-3 * U) << "free-slip walls must not slow the layer";
  EXPECT_LT(std::abs(d_off.back()), 0.01 * d_on.back()) << "free-slip: no momentum lost to the walls";
  // Stokes at the first row (y = dx/2), t = 0.1 s: u = U erf(dx / (4 sqrt(nu t))) = 0.1 U
  EXPECT_LT(u_on, 0.5 * U) << "with friction the fluid at the wall must slow down";
  EXPECT_NEAR(nu_measured, nu_expected, 0.2 * nu_expected);
}

// Issue #16 item 7: the Taylor-Green start sets the analytic pressure p = -rho0 U^2/4 (cos 2kx + cos 2ky),
// k = 2 pi / L (from grad p = -rho (u . grad) u for u = -U cos kx sin ky, v = U sin kx cos ky), decaying as
// exp(-16 pi^2 nu t / L^2) (twice the velocity's rate), through the density of the displaced lattice
// (engine/particles.cpp). scenes/taylor_green_2d.toml at L/25, to t = 0.1 s (an acoustic crossing L / c).
// Pressure is compared with its mean removed (a uniform pressure exerts no force in the periodic box; the
// mean rises as the lattice disorders, 175 Pa by t = 0.1 s from either start). Frame 0 must hold the field
// (relative L2 within 5 %). After it the fluid rings about SPH's own balance: the SPH gradient of the
// pressure wave (wavenumber 2k) is G times the exact one, G = -(1/2k) sum_j V dW/dx_j sin(2k x_j) on the
// lattice (0.87 at L/25, support 4 spacings), so the pressure that holds the vortex is 1/G to 1/G^2 times
// the analytic one; the start may ring by up to twice that excess, 2 (1/G^2 - 1), but not by the
// amplitude itself, as the plain lattice (p = 0 at t = 0, today's start before issue #16) does.
TEST_F(GpuTest, TaylorGreenStartsWithTheAnalyticPressure) {
  Scene s = io::load_scene_file(vksph::test::source_path("scenes/taylor_green_2d.toml"), {"fluid.spacing=0.04"});
  const FluidBox& box = s.fluid.boxes.at(0);
  const double U = box.velocity_amplitude, L = box.max[0] - box.min[0], rho0 = s.fluid.rest_density;
  const double k = 2 * std::numbers::pi / L, nu = s.fluid.viscosity, amplitude = 0.5 * rho0 * U * U;
  Model m = make_model(s);
  const double dx = m.spacing, H = m.support;
  double G = 0, sum_w = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int i = -4; i <= 4; ++i)
      for (int j = -4; j <= 4; ++j) {
        double x = i * dx, r = std::hypot(i, j) * dx;
        if (r >= H) continue;
        if (pass == 0) sum_w += vksph::test::paper_w(s.simulation.kernel, 2, H, r);
        else if (r > 0) G -= vksph::test::paper_dw(s.simulation.kernel, 2, H, r) * x / r * std::sin(2 * k * x) / (2 * k) / sum_w;
      }
  const double ring = 2 * (1 / (G * G) - 1);
  struct Sample { double error, projection; };
  auto samples = [&](ParticleSet* ps) {
    Simulation sim(ctx(), m, false, ps);
    sim.initialize();
    std::vector<Sample> out;
    for (int frame = 0; frame <= 5; ++frame) {
      const double t_out = 0.02 * frame;
      while (sim.time() < t_out - 1e-12) sim.step(std::min(sim.next_dt().dt, t_out - sim.time()));
      EXPECT_EQ(sim.stats().bad_pass, 0u);
      io::Frame f = sim.frame(0);
      const auto& p = vksph::test::point_array(f, "pressure").real;
      const double decay = std::exp(-16 * std::numbers::pi * std::numbers::pi * nu * sim.time() / (L * L));
      double mean = 0;
      for (double x : p) mean += x / double(p.size());
      double e2 = 0, a2 = 0, pa_p = 0;
      for (size_t i = 0; i < f.count(); ++i) {
        double x = f.points[3 * i] - box.min[0], y = f.points[3 * i + 1] - box.min[1];
        double pa = -0.25 * rho0 * U * U * (std::cos(2 * k * x) + std::cos(2 * k * y)) * decay;
        e2 += (p[i] - mean - pa) * (p[i] - mean - pa);
        a2 += pa * pa;
        pa_p += (p[i] - mean) * pa;
      }
      out.push_back({std::sqrt(e2 / a2), pa_p / a2});
    }
    return out;
  };
  ParticleSet plain;  // the plain lattice with the analytic velocity
  for (int j = 0; j < 25; ++j)
    for (int i = 0; i < 25; ++i) {
      double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
      plain.position.push_back({box.min[0] + x, box.min[1] + y, 0});
      plain.velocity.push_back({-U * std::cos(k * x) * std::sin(k * y), U * std::sin(k * x) * std::cos(k * y), 0});
    }
  ParticleSet start = make_fluid(m);
  ASSERT_EQ(start.size(), plain.size());
  std::vector<Sample> with = samples(&start), without = samples(&plain);
  std::printf("taylor-green L/25: amplitude %.0f Pa, G = %.4f, ring bound 2 (1/G^2 - 1) = %.3f\n", amplitude, G, ring);
  for (size_t n = 0; n < with.size(); ++n)
    std::printf("  t = %.2f s: pressure L2 error %.1f %%, projection %.3f (plain lattice %.1f %%, %.3f)\n", 0.02 * n,
                100 * with[n].error, with[n].projection, 100 * without[n].error, without[n].projection);
  EXPECT_LT(with[0].error, 0.05) << "frame 0 holds the analytic pressure";
  for (size_t n = 1; n < with.size(); ++n) EXPECT_LT(with[n].error, ring) << "t = " << 0.02 * n << " s: a start-up transient";
}
