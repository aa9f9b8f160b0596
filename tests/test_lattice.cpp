// engine/particles.cpp, engine/model.cpp: the hexagonal initial lattice (fluid.lattice) against a
// brute-force double-precision oracle. The lattice is generated in the test from its definition
// (columns b apart, points a apart in a column, odd columns raised by a/2, a b = dx^2 fitted to the
// domain) and compared with the engine's particles; every fluid particle of a box filled to its walls
// then starts at rest density (the walls continue the lattice, psi_b = rho0 V_b); the hexagonal
// arrangement has less kernel sum than the square lattice and than the square lattice with every
// other column slid by half a spacing (the mode that rings PCISPH's and DFSPH's tank at rest,
// docs/PHYSICS.md); PCISPH's delta (eq. 8) over the hexagonal prototype; which scenes get it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/solver_registry.h"
#include "engine/solvers/pcisph.h"
#include "io/scene.h"
#include "tests/support/paper_kernels.h"

using namespace vksph;

namespace {

Scene tank(const char* solver, double dx, double fill_height) {
  Scene s;
  s.source = "lattice oracle";
  s.simulation.dimension = 2;
  s.simulation.solver = solver_id(solver);
  s.simulation.kernel = Kernel::cubic_spline;
  s.simulation.gravity = {0.0, -9.81, 0.0};
  s.fluid.spacing = dx;
  s.fluid.support = 2.0;
  s.fluid.speed_of_sound = 20;
  s.domain.min = {-0.13, 0.07, 0.0};  // negative and offset coordinates
  s.domain.max = {0.2, 0.37, 0.0};
  FluidBox b;
  b.min = s.domain.min;
  b.max = {s.domain.max[0], s.domain.min[1] + fill_height, 0.0};
  s.fluid.boxes.push_back(b);
  return s;
}

// Sum of W over every point of a lattice around the origin (generated far enough out).
template <class Point> double kernel_sum(double H, Point&& point) {
  double sum = 0;
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j) {
      Vec3 p = point(i, j);
      sum += test::paper_w(Kernel::cubic_spline, 2, H, std::hypot(p[0], p[1]));
    }
  return sum;
}

}  // namespace

// The engine's fluid and wall particles are the lattice of the definition, and with m = rho0 / sum W
// (and psi_b = m) every fluid particle of a box filled to its lid sees exactly rho0, at the walls and
// in the corners as inside.
TEST(HexagonalLattice, ParticlesAreTheDefinitionsAndStartAtRestDensityEverywhere) {
  for (double dx : {0.02, 0.0137}) {
    Scene s = tank("pcisph", dx, 0.3);
    Model m = make_model(s);
    ASSERT_TRUE(m.hexagonal);
    const double W = 0.33, Hd = 0.3;
    const int nc = int(std::lround(W / (dx * std::sqrt(std::sqrt(3.0) / 2)))),
              nr = int(std::lround(Hd / (dx * std::sqrt(2 / std::sqrt(3.0)))));
    const double b = W / nc, a = Hd / nr;
    EXPECT_EQ(m.hex_columns, nc);
    EXPECT_EQ(m.hex_rows, nr);
    EXPECT_NEAR(m.hex_b, b, 1e-15);
    EXPECT_NEAR(m.hex_a, a, 1e-15);
    EXPECT_NEAR(a * b, dx * dx, 0.05 * dx * dx) << "about the square lattice's number density";
    EXPECT_NEAR(b / a, std::sqrt(3.0) / 2, 0.05) << "about equilateral";

    ParticleSet fluid = make_fluid(m), walls = make_boundary(m);
    ASSERT_EQ(fluid.position.size(), size_t(nc) * size_t(nr));
    auto on_lattice = [&](const Vec3& p) {
      double c = (p[0] - s.domain.min[0]) / b - 0.5;
      long ci = std::lround(c);
      double k = (p[1] - s.domain.min[1]) / a - 0.25 - 0.5 * double(((ci % 2) + 2) % 2);
      return std::abs(c - double(ci)) < 1e-9 && std::abs(k - std::round(k)) < 1e-9;
    };
    for (const auto& p : fluid.position) {
      ASSERT_TRUE(on_lattice(p)) << p[0] << " " << p[1];
      ASSERT_TRUE(p[0] > s.domain.min[0] && p[0] < s.domain.max[0] && p[1] > s.domain.min[1] && p[1] < s.domain.max[1]);
    }
    // every lattice point outside the domain within the support of it is a wall particle, and only those
    size_t expected_walls = 0;
    for (int c = -10; c < nc + 10; ++c)
      for (int k = -10; k < nr + 10; ++k) {
        double x = s.domain.min[0] + (c + 0.5) * b, y = s.domain.min[1] + (k + 0.25 + 0.5 * (((c % 2) + 2) % 2)) * a;
        double ox = std::max({s.domain.min[0] - x, x - s.domain.max[0], 0.0});
        double oy = std::max({s.domain.min[1] - y, y - s.domain.max[1], 0.0});
        bool outside = ox > 0 || oy > 0;
        expected_walls += outside && ox * ox + oy * oy < m.support * m.support;
      }
    EXPECT_EQ(walls.position.size(), expected_walls);
    for (const auto& p : walls.position) ASSERT_TRUE(on_lattice(p));

    // the density of every fluid particle, brute force in double, walls as fluid of mass psi = rho0 V_b
    const double psi = s.fluid.rest_density * m.boundary_volume;
    EXPECT_NEAR(psi, m.mass, 1e-12 * m.mass);
    double worst = 0;
    for (const auto& x : fluid.position) {
      double rho = 0;
      for (const auto& y : fluid.position)
        rho += m.mass * test::paper_w(Kernel::cubic_spline, 2, m.support, std::hypot(x[0] - y[0], x[1] - y[1]));
      for (const auto& y : walls.position)
        rho += psi * test::paper_w(Kernel::cubic_spline, 2, m.support, std::hypot(x[0] - y[0], x[1] - y[1]));
      worst = std::max(worst, std::abs(rho / s.fluid.rest_density - 1));
    }
    EXPECT_LT(worst, 1e-9) << "dx " << dx;
  }
}

// The reason for the lattice: at the square lattice's number density the hexagonal arrangement has
// the least kernel sum; the square lattice with every other column slid by s spacings loses kernel sum
// at second order in s, so a solver that resists only compression lets gravity close the room up.
TEST(HexagonalLattice, HasLessKernelSumThanTheSquareLatticeAndItsSlidColumns) {
  const double dx = 1.0, H = 2.0;
  const double a = dx * std::sqrt(2 / std::sqrt(3.0)), b = a * std::sqrt(3.0) / 2;
  double square = kernel_sum(H, [&](int i, int j) { return Vec3{i * dx, j * dx, 0}; });
  double hexagonal = kernel_sum(H, [&](int i, int j) { return Vec3{i * b, (j + 0.5 * (((i % 2) + 2) % 2)) * a, 0}; });
  std::printf("kernel sum dx^2: square %.6f, hexagonal %.6f\n", square, hexagonal);
  double last = square;
  for (double slide : {0.1, 0.25, 0.5}) {
    double slid = kernel_sum(H, [&](int i, int j) { return Vec3{i * dx, (j + slide * (((i % 2) + 2) % 2)) * dx, 0}; });
    std::printf("  every other column slid by %.2f dx: %.6f\n", slide, slid);
    EXPECT_LT(slid, last) << slide;
    EXPECT_GT(slid, hexagonal) << slide;
    last = slid;
  }
  EXPECT_LT(hexagonal, square);
  // the engine's mass and V_b come from the hexagonal sum (fitted a, b: within 1e-3 of equilateral)
  Scene s = tank("dfsph", 0.01, 0.2);
  Model m = make_model(s);
  ASSERT_TRUE(m.hexagonal);
  double fitted = 0;
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j)
      fitted += test::paper_w(Kernel::cubic_spline, 2, m.support,
                              std::hypot(i * m.hex_b, (j + 0.5 * (((i % 2) + 2) % 2)) * m.hex_a));
  EXPECT_NEAR(m.mass, s.fluid.rest_density / fitted, 1e-12 * m.mass);
  EXPECT_NEAR(m.boundary_volume, 1 / fitted, 1e-12 / fitted);
}

// PCISPH's delta (Solenthaler & Pajarola 2009, eq. 8) over the hexagonal prototype neighbourhood.
TEST(HexagonalLattice, PcisphDeltaIsEquation8OverTheHexagonalPrototype) {
  Scene s = tank("pcisph", 0.01, 0.2);
  Model m = make_model(s);
  ASSERT_TRUE(m.hexagonal);
  double g2 = 0;
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j) {
      double r = std::hypot(i * m.hex_b, (j + 0.5 * (((i % 2) + 2) % 2)) * m.hex_a);
      if (r > 0 && r < m.support) g2 += std::pow(test::paper_dw(Kernel::cubic_spline, 2, m.support, r), 2);
    }
  const double v = m.mass / s.fluid.rest_density;
  EXPECT_NEAR(pcisph_delta(m), 1 / (2 * v * v * g2), 1e-9 * pcisph_delta(m));
}

// auto: hexagonal for the solvers that hold rho0 (PCISPH, DFSPH) where the scene allows it, square
// otherwise; an explicit "hexagonal" the scene cannot use is refused with one line naming the key.
TEST(HexagonalLattice, WhichScenesGetIt) {
  EXPECT_TRUE(make_model(tank("pcisph", 0.02, 0.2)).hexagonal);
  EXPECT_TRUE(make_model(tank("dfsph", 0.02, 0.2)).hexagonal);
  EXPECT_FALSE(make_model(tank("wcsph", 0.02, 0.2)).hexagonal);
  Scene with_obstacle = tank("dfsph", 0.02, 0.2);
  with_obstacle.obstacles.push_back({});
  with_obstacle.obstacles.back().min = {0.1, 0.07, 0.0};
  with_obstacle.obstacles.back().max = {0.15, 0.12, 0.0};
  EXPECT_FALSE(make_model(with_obstacle).hexagonal);
  Scene square = tank("pcisph", 0.02, 0.2);
  square.fluid.lattice = Lattice::square;
  EXPECT_FALSE(make_model(square).hexagonal);

  const std::string base =
      "[simulation]\ndimension = 2\nsolver = \"SOLVER\"\nend_time = 0.1\n[fluid]\nspacing = 0.02\nlattice = \"hexagonal\"\n"
      "[[fluid.box]]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n[domain]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\nEXTRA\n";
  auto message = [&](const std::string& solver, const std::string& extra) -> std::string {
    std::string t = base;
    t.replace(t.find("SOLVER"), 6, solver);
    t.replace(t.find("EXTRA"), 5, extra);
    try {
      io::load_scene_text(t, "hex.toml");
    } catch (const io::SceneError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message("dfsph", ""), "");
  EXPECT_EQ(message("pcisph", ""), "");
  std::string wcsph = message("wcsph", "");
  EXPECT_NE(wcsph.find("hex.toml:7:11: error: fluid.lattice = \"hexagonal\" works with"), std::string::npos) << wcsph;
  std::string periodic_msg = message("dfsph", "periodic = [true, false]");
  EXPECT_NE(periodic_msg.find("hex.toml:7:11: error: fluid.lattice = \"hexagonal\" cannot be used here: a periodic axis"),
            std::string::npos)
      << periodic_msg;
  EXPECT_EQ(std::count(periodic_msg.begin(), periodic_msg.end(), '\n'), 0);
}
