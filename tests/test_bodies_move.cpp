// Moving [[body]]s on the device (issue 19): the move pass against a rigid-motion oracle written here
// (double precision, random poses, rotations in 2D and 3D, sizes 0, 1, odd), the plan (the pass and
// its buffers only with a moving body), a piston pushed into water at constant speed (mass kept, no
// particle through the moving wall, the water level rises as incompressibility says, in every
// solver), the boundary series, and a bitwise resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "engine/bodies.h"
#include "engine/fields.h"
#include "engine/model.h"
#include "engine/simulation.h"
#include "engine/solver.h"
#include "io/atomic_file.h"
#include "io/pvd.h"
#include "io/scene.h"
#include "io/vtu.h"
#include "tests/support/gpu_test.h"
#include "tests/support/paper_kernels.h"
#include "tests/support/resumed_run.h"

namespace vksph {
namespace {

namespace fs = std::filesystem;
using test::GpuTest;
using test::run_cli;
using test::temp_dir;

constexpr double kPi = std::numbers::pi;

// ---- the move pass against its oracle ---------------------------------------------------------

// x = p + d + R(k, theta) (x0 - p), R by Rodrigues' formula (cos I + sin [k]x + (1 - cos) k k^T);
// v = u + omega k x (x - p - d).
void rigid_oracle(const BodyPose& q, const Vec3& x0, Vec3& x, Vec3& v) {
  const Vec3& k = q.axis;
  const double c = std::cos(q.angle), s = std::sin(q.angle);
  Vec3 r{x0[0] - q.pivot[0], x0[1] - q.pivot[1], x0[2] - q.pivot[2]};
  const double kr = k[0] * r[0] + k[1] * r[1] + k[2] * r[2];
  const Vec3 kxr{k[1] * r[2] - k[2] * r[1], k[2] * r[0] - k[0] * r[2], k[0] * r[1] - k[1] * r[0]};
  Vec3 rr{};
  for (int a = 0; a < 3; ++a) rr[a] = c * r[a] + s * kxr[a] + (1 - c) * kr * k[a];
  const Vec3 kxrr{k[1] * rr[2] - k[2] * rr[1], k[2] * rr[0] - k[0] * rr[2], k[0] * rr[1] - k[1] * rr[0]};
  for (int a = 0; a < 3; ++a) {
    x[a] = q.pivot[a] + q.displacement[a] + rr[a];
    v[a] = q.velocity[a] + q.angular_velocity * kxrr[a];
  }
}

class MoveBodies : public GpuTest {};

TEST_F(MoveBodies, PassPlacesEveryParticleByItsBodysRigidMotion) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (bool fp64 : {false, true})
    for (int d : {2, 3})
      for (uint32_t n : {0u, 1u, 7u, 1001u})
        for (uint32_t periodic : {0u, 1u}) {  // x periodic over [-2, 2): the body wraps
        const int bodies = 3;
        std::vector<BodyPose> poses(bodies);
        for (auto& q : poses) {
          for (int a = 0; a < d; ++a) {
            q.pivot[a] = 2 * u(rng);
            q.displacement[a] = 0.5 * u(rng);
            q.velocity[a] = u(rng);
          }
          q.angle = kPi * u(rng);
          q.angular_velocity = 3 * u(rng);
          if (d == 3) {
            Vec3 k{u(rng), u(rng), u(rng)};
            const double len = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
            for (auto& c : k) c /= len;
            q.axis = k;
          }
        }
        // rest positions with negative coordinates too; body 0 = walls (stay, v = 0)
        std::vector<double> ref(4ull * n);
        std::vector<Vec3> x0(n);
        std::vector<uint32_t> body(n);
        for (uint32_t i = 0; i < n; ++i) {
          for (int a = 0; a < d; ++a) x0[i][a] = 3 * u(rng);
          body[i] = uint32_t(rng() % (bodies + 1));
          for (int a = 0; a < 3; ++a) ref[4ull * i + a] = x0[i][a];
          ref[4ull * i + 3] = body[i];
        }
        std::vector<double> motion;
        for (const auto& q : poses) {
          RigidMotion m = rigid_motion(q);
          for (const Vec3& v : {m.rotation[0], m.rotation[1], m.rotation[2], m.translation, m.velocity,
                                m.angular_velocity, m.centre})
            motion.insert(motion.end(), {v[0], v[1], v[2], 0.0});
        }
        const uint64_t rb = fp64 ? 8 : 4, bytes = std::max<uint64_t>(16, 4 * rb * n);
        gpu::Buffer bref(ctx(), bytes, "ref"), bmotion(ctx(), motion.size() * rb, "motion"),
            pos(ctx(), bytes, "pos"), vel(ctx(), bytes, "vel"), id(ctx(), std::max<uint64_t>(16, 4ull * n), "id");
        auto rbytes = pack_reals(ref, fp64), mbytes = pack_reals(motion, fp64);
        if (n) bref.upload(rbytes.data(), rbytes.size());
        bmotion.upload(mbytes.data(), mbytes.size());
        gpu::Buffer params(ctx(), sizeof(gpu::SimParamsD), "params");
        if (fp64) {
          gpu::SimParamsD sp{};
          sp.domain_min = {-2, -5, -5, 0}, sp.domain_max = {2, 5, 5, 0};
          params.upload(&sp, sizeof sp);
        } else {
          gpu::SimParamsF sp{};
          sp.domain_min = {-2, -5, -5, 0}, sp.domain_max = {2, 5, 5, 0};
          params.upload(&sp, sizeof sp);
        }
        gpu::Bindings set(ctx());
        set.bind(gpu::B_PARAMS, params).bind(gpu::B_BODY_REFERENCE, bref).bind(gpu::B_BODY_MOTION, bmotion).bind(gpu::B_POSITION, pos)
            .bind(gpu::B_VELOCITY, vel).bind(gpu::B_ID, id);
        gpu::Stream s(ctx());
        s.begin();
        gpu::StepPush p{};
        p.n = n;
        s.dispatch(ctx().pipeline("move_bodies", fp64, {{gpu::SPEC_DIMENSION, uint32_t(d)}, {gpu::SPEC_PERIODIC, periodic}}),
                   set, p, n);
        s.submit_and_wait();
        if (n == 0) continue;
        auto get = [&](const gpu::Buffer& b) {
          std::vector<double> out(4ull * n);
          if (fp64) {
            auto r = b.read<double>(out.size());
            std::copy(r.begin(), r.end(), out.begin());
          } else {
            auto r = b.read<float>(out.size());
            std::copy(r.begin(), r.end(), out.begin());
          }
          return out;
        };
        auto gx = get(pos), gv = get(vel);
        auto gid = id.read<uint32_t>(n);
        const double tol = fp64 ? 1e-12 : 2e-5;  // |x| up to ~6 m, |v| up to ~20 m/s
        for (uint32_t i = 0; i < n; ++i) {
          Vec3 x = x0[i], v{0, 0, 0};
          if (body[i]) rigid_oracle(poses[body[i] - 1], x0[i], x, v);
          if (body[i] && periodic) x[0] = -2 + (x[0] + 2) - 4 * std::floor((x[0] + 2) / 4);
          if (d == 2) x[2] = v[2] = 0;
          for (int a = 0; a < 3; ++a) {
            double dx = gx[4ull * i + a] - x[a];
            if (periodic && a == 0 && std::abs(std::abs(dx) - 4) < 1e-3) dx = std::abs(dx) - 4;  // wrapped at the seam
            ASSERT_NEAR(dx, 0.0, tol * 6) << "fp64 " << fp64 << " d " << d << " n " << n << " i " << i;
            if (periodic && a == 0 && body[i]) ASSERT_TRUE(gx[4ull * i] >= -2 && gx[4ull * i] < 2);
            ASSERT_NEAR(gv[4ull * i + a], v[a], tol * 20) << "fp64 " << fp64 << " d " << d << " n " << n << " i " << i;
          }
          EXPECT_EQ(gx[4ull * i + 3], 1.0);
          EXPECT_EQ(gid[i], i);
        }
      }
}

// compute_forces' wall viscosity with a moving body: a disc turning about its centre (so v_b varies
// over it) among jittered fluid particles with random velocities, DFSPH (compute_forces has no
// pressure term there) with laminar viscosity, at t = 0.3 s. Oracle: Morris et al. 1997, eq. 8, with
// v_i - v_b, v_b = omega x (x_b - c) from the host kinematics at the rest positions, the walls'
// beta v_i; the densities are the run's (compute_density has its own oracle).
TEST_F(MoveBodies, WallViscosityUsesTheBodysVelocity) {
  for (bool fp64 : {false, true}) {
    Scene s = io::load_scene_text(
        std::string("[simulation]\ndimension = 2\nend_time = 1.0\nsolver = \"dfsph\"\ngravity = [0.0, -9.81]\n"
                    "precision = \"") + (fp64 ? "float64" : "float32") +
            "\"\n[fluid]\nspacing = 0.01\nviscosity = 0.01\nviscosity_model = \"laminar\"\n"
            "[[fluid.box]]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n[domain]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n"
            "[output]\nfields = [\"acceleration\"]\n"
            "[[body]]\nname = \"rotor\"\nshape = \"sphere\"\ncenter = [0.1, 0.1]\nradius = 0.035\n"
            "motion = \"rotate\"\nangular_velocity = 3.0\n",
        "<rotor>");
    Model m = make_model(s);
    ASSERT_TRUE(m.bodies_move);
    ParticleSet fluid = make_fluid(m);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (size_t i = 0; i < fluid.size(); ++i)
      for (int a = 0; a < 2; ++a) fluid.position[i][a] += 0.2 * m.spacing * u(rng), fluid.velocity[i][a] = 0.3 * u(rng);
    Simulation sim(ctx(), m, false, &fluid);
    const double t = 0.3;
    sim.set_clock(t, 0);
    std::vector<uint32_t> ids(fluid.size());
    for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    sim.set_state(fluid.position, fluid.velocity, ids, {});
    io::Frame f = sim.frame(0), b = sim.boundary_frame();
    const auto& acc = test::point_array(f, "acceleration").real;
    const auto& rho = test::point_array(f, "density").real;
    const auto& body = test::point_array(b, "body").integer;
    ParticleSet rest = make_boundary(m);
    ASSERT_EQ(rest.size(), b.count());
    const BodyPose pose = body_pose(s.bodies[0], t, 9.81, 2);
    ASSERT_NE(pose.angle, 0.0);
    const double H = m.support, h = H / 2, nu = s.fluid.viscosity, psi = s.fluid.rest_density * m.boundary_volume;
    auto dW = [&](double r) { return test::paper_dw(s.simulation.kernel, 2, H, r); };
    double worst = 0, scale = 0;
    int near_body = 0;
    for (size_t i = 0; i < f.count(); ++i) {
      const Vec3 xi{f.points[3 * i], f.points[3 * i + 1], 0}, vi = fluid.velocity[i];
      Vec3 a = s.simulation.gravity;
      auto visc = [&](const Vec3& xj, const Vec3& vij, double mj, double rhoj) {
        const double rx = xi[0] - xj[0], ry = xi[1] - xj[1], len = std::sqrt(rx * rx + ry * ry);
        if (len >= H || len == 0) return false;
        const double c = mj * nu * (rho[i] + rhoj) / (rho[i] * rhoj) * len * dW(len) / (len * len + 0.01 * h * h);
        a[0] += c * vij[0], a[1] += c * vij[1];
        return true;
      };
      for (size_t j = 0; j < f.count(); ++j)
        if (j != i) visc({f.points[3 * j], f.points[3 * j + 1], 0}, {vi[0] - fluid.velocity[j][0], vi[1] - fluid.velocity[j][1], 0},
                         m.mass, rho[j]);
      for (size_t k = 0; k < b.count(); ++k) {
        const Vec3 xb{b.points[3 * k], b.points[3 * k + 1], 0};
        Vec3 vb{0, 0, 0}, x0 = rest.position[k];
        if (body[k] == 1) {
          Vec3 xr;
          rigid_oracle(pose, x0, xr, vb);
          EXPECT_NEAR(xr[0], xb[0], 1e-6);  // the boundary frame is the moved body
        }
        const double beta = body[k] == 1 ? 1.0 : test::no_slip_factor(s, 2, xi, xb);
        if (visc(xb, {beta * vi[0] - vb[0], beta * vi[1] - vb[1], 0}, psi, s.fluid.rest_density) && body[k] == 1)
          ++near_body;
      }
      for (int c = 0; c < 2; ++c) {
        worst = std::max(worst, std::abs(acc[3 * i + c] - a[c]));
        scale = std::max(scale, std::abs(a[c]));
      }
    }
    EXPECT_GT(near_body, 100) << "fluid-body pairs";
    EXPECT_LT(worst, (fp64 ? 1e-9 : 2e-4) * scale) << "fp64 " << fp64 << ": largest |a - oracle| " << worst
                                                   << " of |a| up to " << scale;
    std::printf("wall viscosity with a turning disc (%s): max |a - oracle| = %.3g of |a| up to %.3g m/s^2\n",
                fp64 ? "float64" : "float32", worst, scale);
  }
}

// A turning body's wall pressure (WCSPH): a 6 cm square block in still water 0.3 m deep turns about
// its centre at 1 rad/s. Its centre is a symmetry point of the lattice, so after a quarter, half and
// three quarters of a turn its particles are on the lattice points they had at rest. The fluid is
// that lattice outside the block, at rest; it is the same configuration at t = 0, pi/2, pi and 3pi/2
// within two supports of the block (the floor and the free surface are farther), and the pressure
// force of the water on the block must be the same every time, to float32 round-off (symmetry, the
// reference). A per-particle head_b kept from the rest pose is wrong on the turned block (at half a
// turn the bottom layer carries the top layer's head: before head_b turned with the block, the
// head's share of the force, 2.37 N/m down at rest, turned with the block, 2.37 N/m along +x at a
// quarter turn, up at half a turn). The block's rigid velocity enters the
// viscosity only, which body_loads does not include.
TEST_F(MoveBodies, TurningBodysWallPressureTurnsWithIt) {
  const double dx = 0.01, side = 0.06, cx = 0.2, cy = 0.15;
  for (bool fp64 : {false, true}) {
    Scene s = io::load_scene_text(
        std::string("[simulation]\ndimension = 2\nend_time = 10.0\nprecision = \"") +
            (fp64 ? "float64" : "float32") +
            "\"\n[fluid]\nspacing = 0.01\n[[fluid.box]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.3]\n"
            "[domain]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\n"
            "[[body]]\nname = \"block\"\nmin = [0.17, 0.12]\nmax = [0.23, 0.18]\nmotion = \"rotate\"\n"
            "center = [0.2, 0.15]\nangular_velocity = 1.0\n",
        "<turning block>");
    Model m = make_model(s);
    ASSERT_TRUE(m.bodies_turn);
    ParticleSet fluid;  // the plain lattice outside the block (no hydrostatic settling: it is not symmetric)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 40; ++i) {
        const double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
        if (std::abs(x - cx) < side / 2 && std::abs(y - cy) < side / 2) continue;
        fluid.position.push_back({x, y, 0});
        fluid.velocity.push_back({0, 0, 0});
      }
    std::vector<uint32_t> ids(fluid.position.size());
    for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    Simulation sim(ctx(), m, false, &fluid);
    std::vector<Vec3> force;
    for (int quarter = 0; quarter < 4; ++quarter) {
      sim.set_clock(quarter * kPi / 2, 0);
      sim.set_state(fluid.position, fluid.velocity, ids, {});
      auto loads = sim.body_loads();
      ASSERT_EQ(loads.size(), 1u);
      force.push_back(loads[0].force);
      std::printf("%s: block turned %3d deg: pressure force (%.5f, %.5f) N/m\n", fp64 ? "float64" : "float32",
                  90 * quarter, loads[0].force[0], loads[0].force[1]);
    }
    // the force is a sum of pair terms of the size of the pressure on the block's perimeter,
    // rho0 g (0.3 - cy) 4 side = 353 N/m; float32 keeps it to 1e-3 of that (the Tait EOS amplifies
    // the density's round-off by 7 c^2 rho0; measured 0.09 N/m), float64 to 1e-9
    const double scale = 1000 * 9.81 * (0.3 - cy) * 4 * side;
    for (int q = 1; q < 4; ++q)
      for (int c = 0; c < 2; ++c)
        EXPECT_NEAR(force[q][c], force[0][c], (fp64 ? 1e-9 : 1e-3) * scale)
            << 90 * q << " deg, component " << c << ": the same configuration";
  }
}

// The same in 3D about a horizontal axis (x): a 4 cm cube (2 x 2 x 2 particles) centred at a lattice
// symmetry point in still water 0.22 m deep, dx 0.02, turned by quarter turns about x at 1 rad/s; the
// walls and the free surface are at least two supports away from the cube.
TEST_F(MoveBodies, TurningBodysWallPressureTurnsWithItIn3D) {
  const double dx = 0.02, side = 0.04, c = 0.1, depth = 0.22;
  for (bool fp64 : {false, true}) {
    Scene s = io::load_scene_text(
        std::string("[simulation]\ndimension = 3\nend_time = 10.0\nprecision = \"") + (fp64 ? "float64" : "float32") +
            "\"\n[fluid]\nspacing = 0.02\n[[fluid.box]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.22, 0.2]\n"
            "[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.24, 0.2]\n"
            "[[body]]\nname = \"cube\"\nmin = [0.08, 0.08, 0.08]\nmax = [0.12, 0.12, 0.12]\nmotion = \"rotate\"\n"
            "center = [0.1, 0.1, 0.1]\naxis = [1.0, 0.0, 0.0]\nangular_velocity = 1.0\n",
        "<turning cube>");
    Model m = make_model(s);
    ASSERT_TRUE(m.bodies_turn);
    ParticleSet fluid;
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 10; ++i) {
          const Vec3 x{(i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx};
          if (std::abs(x[0] - c) < side / 2 && std::abs(x[1] - c) < side / 2 && std::abs(x[2] - c) < side / 2) continue;
          fluid.position.push_back(x);
          fluid.velocity.push_back({0, 0, 0});
        }
    ASSERT_EQ(fluid.position.size(), 1092u);
    std::vector<uint32_t> ids(fluid.position.size());
    for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    Simulation sim(ctx(), m, false, &fluid);
    std::vector<Vec3> force;
    for (int quarter = 0; quarter < 4; ++quarter) {
      sim.set_clock(quarter * kPi / 2, 0);
      sim.set_state(fluid.position, fluid.velocity, ids, {});
      auto loads = sim.body_loads();
      ASSERT_EQ(loads.size(), 1u);
      force.push_back(loads[0].force);
      std::printf("%s: cube turned %3d deg about x: pressure force (%.5f, %.5f, %.5f) N\n", fp64 ? "float64" : "float32",
                  90 * quarter, loads[0].force[0], loads[0].force[1], loads[0].force[2]);
    }
    // the pressure on the cube's surface, rho0 g (depth - c) 6 side^2 = 11.3 N, as the scale
    const double scale = 1000 * 9.81 * (depth - c) * 6 * side * side;
    for (int q = 1; q < 4; ++q)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(force[q][a], force[0][a], (fp64 ? 1e-9 : 1e-3) * scale)
            << 90 * q << " deg, component " << a << ": the same configuration";
  }
}

// ---- scenes -------------------------------------------------------------------------------------

std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A closed 2D box 0.3 m x 0.3 m, water 0.1 m deep right of a piston (the box x in [0, 0.04]), which
// a table motion pushes at 0.1 m/s from t = 0.
std::string piston_scene(const std::string& dir, const std::string& extra = "",
                         const std::string& motion = "motion = \"table\"\nfile = \"push.csv\"\ncenter = [0.02, 0.15]\n",
                         const std::string& file = "piston.toml") {
  write_text(dir + "/push.csv", "t,x,y\n1.0,0.1,0.0\n");
  return write_text(dir + "/" + file,
                    "[simulation]\ndimension = 2\nend_time = 0.3\n[fluid]\nspacing = 0.01\n"
                    "viscosity_model = \"artificial\"\nartificial_alpha = 0.02\n"
                    "[[fluid.box]]\nmin = [0.04, 0.0]\nmax = [0.3, 0.1]\n"
                    "[domain]\nmin = [0.0, 0.0]\nmax = [0.3, 0.3]\n[output]\nevery = 0.05\n"
                    "[[body]]\nname = \"piston\"\nmin = [0.0, 0.0]\nmax = [0.04, 0.3]\n" + motion + extra);
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST(MovingBodiesPlan, TheMovePassAndItsBuffersExistOnlyWithAMovingBody) {
  const std::string dir = temp_dir("bodies_move_plan");
  const std::string file = piston_scene(dir), still = piston_scene(dir, "", "", "still.toml");
  for (const auto& row : solver_registry()) {
    const std::string solver = std::string("simulation.solver=\"") + row.name + "\"";
    Model moving = make_model(io::load_scene_file(file, {solver}));
    Model fixed = make_model(io::load_scene_file(still, {solver}));
    ASSERT_TRUE(moving.bodies_move);
    ASSERT_FALSE(fixed.bodies_move);
    Plan pm = make_plan(moving, 100, 200, 64), pf = make_plan(fixed, 100, 200, 64);
    EXPECT_TRUE(has(pm.step_passes, "move_bodies")) << row.name;
    EXPECT_TRUE(has(pm.setup_passes, "move_bodies")) << row.name;
    EXPECT_FALSE(has(pf.step_passes, "move_bodies")) << row.name;
    EXPECT_FALSE(has(pf.setup_passes, "move_bodies")) << row.name;
    auto names = [](const Plan& p) {
      std::vector<std::string> v;
      for (const auto& b : p.buffers) v.push_back(b.name);
      return v;
    };
    EXPECT_TRUE(has(names(pm), "body_reference") && has(names(pm), "body_motion")) << row.name;
    EXPECT_FALSE(has(names(pf), "body_reference") || has(names(pf), "body_motion")) << row.name;
    // the static scene's plan is the one without the pass: same passes, less the move and the re-sort
    EXPECT_GT(pm.step_passes.size(), pf.step_passes.size()) << row.name;
    // a body that only translates has no turned head_b; one that turns has it under WCSPH alone
    EXPECT_FALSE(moving.bodies_turn) << row.name;
    EXPECT_FALSE(has(names(pm), "body_rest_offset")) << row.name;
    const std::string turning = piston_scene(dir, "", "motion = \"rotate\"\ncenter = [0.02, 0.15]\nangular_velocity = 0.1\n",
                                             "turning.toml");
    Model turns = make_model(io::load_scene_file(turning, {solver}));
    ASSERT_TRUE(turns.bodies_turn);
    EXPECT_EQ(has(names(make_plan(turns, 100, 200, 64)), "body_rest_offset"), row.name == std::string("wcsph"))
        << row.name;
  }
}

// The water between the piston and the far wall: no particle lost or behind the piston face, and
// the mean height of the water follows the shrinking box, h = h0 L / (L - U t) (incompressible).
void expect_piston_physics(const std::string& solver, const std::string& sets = "") {
  const std::string dir = temp_dir("bodies_move_piston_" + solver + (sets.empty() ? "" : "_sets"));
  const std::string out = dir + "/run";
  auto r = run_cli("run " + piston_scene(dir) + " -o " + out + " --quiet --set simulation.solver=" + solver + sets);
  ASSERT_EQ(r.status, 0) << r.output;
  auto frames = io::PvdSeries::read_pvd(out + "/particles.pvd");
  auto boundary = io::PvdSeries::read_pvd(out + "/boundary.pvd");
  ASSERT_EQ(frames.size(), 7u);
  ASSERT_EQ(boundary.size(), frames.size()) << "one boundary VTU per frame";
  const double U = 0.1, L = 0.3 - 0.04, dx = 0.01;
  double y0 = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const double t = frames[k].time;
    io::Frame f = io::read_vtu(out + "/" + frames[k].file);
    io::Frame b = io::read_vtu(out + "/" + boundary[k].file);
    ASSERT_EQ(f.count(), 26u * 10u) << solver;
    // the body's particles moved by U t, its velocity is U (the walls' 0)
    const auto* body = b.find("body");
    const auto* bv = b.find("velocity");
    ASSERT_TRUE(body && bv);
    double face = -1;
    for (size_t i = 0; i < b.count(); ++i)
      if (body->integer[i] == 1) {
        face = std::max(face, b.points[3 * i]);
        EXPECT_NEAR(bv->real[3 * i], t > 0 ? U : 0.0, 1e-6) << solver << " t " << t;
      } else {
        EXPECT_EQ(bv->real[3 * i], 0.0);
      }
    EXPECT_NEAR(face, 0.035 + U * t, 1e-6) << solver << ": the piston's outer particle layer at t = " << t;
    double ymean = 0, xmin = 1;
    for (size_t i = 0; i < f.count(); ++i) {
      ymean += f.points[3 * i + 1] / double(f.count());
      xmin = std::min(xmin, f.points[3 * i]);
    }
    // no particle behind the piston's surface (its particles reach face; the surface is dx/2 beyond)
    EXPECT_GT(xmin, face) << solver << " t " << t;
    if (k == 0) y0 = ymean;
    const double want = y0 * L / (L - U * t);
    std::printf("%s t = %.2f: piston face %.4f m, first fluid particle %.4f m, mean height %.5f m, by volume %.5f m\n",
                solver.c_str(), t, face, xmin, ymean, want);
    // at the end (the surge has crossed the tank, 0.26 m at sqrt(g h) = 1 m/s): the rise of the mean
    // height is the incompressible one less what the solver's density tolerance lets it compress
    // (measured: WCSPH 95 %, DFSPH 89 %, PCISPH 85 %)
    if (k + 1 == frames.size()) {
      const double rise = (ymean - y0) / (want - y0);
      EXPECT_GT(rise, 0.8) << solver << ": mean height " << ymean << ", by volume " << want;
      EXPECT_LT(rise, 1.1) << solver << ": mean height " << ymean << ", by volume " << want;
    }
  }
  auto rows = test::read_csv_rows(out + "/log.csv");
  auto lost = size_t(std::find(rows[0].begin(), rows[0].end(), "lost_particles") - rows[0].begin());
  for (size_t k = 1; k < rows.size(); ++k) EXPECT_EQ(rows[k][lost], "0") << solver;
  // bodies.csv: the piston's displacement and velocity
  auto brows = test::read_csv_rows(out + "/bodies.csv");
  ASSERT_EQ(brows.size(), 8u);
  EXPECT_EQ(brows.back()[2], "0.03");
  EXPECT_EQ(brows.back()[4], "0.1");
}

TEST(MovingBodies, PistonPushesTheWaterUpWcsph) { expect_piston_physics("wcsph"); }
TEST(MovingBodies, PistonPushesTheWaterUpPcisph) { expect_piston_physics("pcisph"); }
TEST(MovingBodies, PistonPushesTheWaterUpDfsph) { expect_piston_physics("dfsph"); }
TEST(MovingBodies, PistonPushesTheWaterUpContinuity) {
  expect_piston_physics("wcsph", " --set fluid.density=continuity --set fluid.density_diffusion=fourtakas");
}

// Stokes' second problem (Stokes 1851; Landau & Lifshitz, Fluid Mechanics §24): a plate oscillating in
// its own plane, u = U cos(w t), drags the fluid above it only through the wall viscosity with the
// body's velocity: u(y, t) = U exp(-y / delta) cos(w t - y / delta), delta = sqrt(2 nu / w), y from
// the plate's surface. A periodic channel (the plate wraps), laminar viscosity (Morris et al. 1997),
// no gravity; compared after 2.5, 2.75 and 3 periods, rows up to 2 delta, within 0.1 U.
TEST(MovingBodies, OscillatingPlateDragsTheStokesLayer) {
  const double dx = 0.002, nu = 1e-3, T = 0.5, A = 0.004, w = 2 * kPi / T, U = A * w;
  const double delta = std::sqrt(2 * nu / w), surface = 0.006;
  const std::string dir = temp_dir("bodies_move_stokes");
  const std::string scene = write_text(
      dir + "/stokes.toml",
      "[simulation]\ndimension = 2\nend_time = 1.5\ngravity = [0.0, 0.0]\n[fluid]\nspacing = 0.002\n"
      "viscosity = 1e-3\nviscosity_model = \"laminar\"\nspeed_of_sound = 1.0\n"
      "[[fluid.box]]\nmin = [0.0, 0.006]\nmax = [0.02, 0.07]\n"
      "[domain]\nmin = [0.0, 0.0]\nmax = [0.02, 0.07]\nperiodic = [true, false]\n[output]\nevery = 0.125\n"
      "[[body]]\nname = \"plate\"\nmin = [0.0, 0.0]\nmax = [0.02, 0.006]\nmotion = \"oscillate\"\n"
      "direction = [1.0, 0.0]\namplitude = 0.004\nperiod = 0.5\n");
  const std::string out = dir + "/run";
  auto r = run_cli("run " + scene + " -o " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  auto frames = io::PvdSeries::read_pvd(out + "/particles.pvd");
  ASSERT_EQ(frames.size(), 13u);
  for (size_t k = 10; k < frames.size(); ++k) {
    const double t = frames[k].time;
    io::Frame f = io::read_vtu(out + "/" + frames[k].file);
    const auto* v = f.find("velocity");
    ASSERT_TRUE(v);
    const int rows = int(2 * delta / dx) + 1;
    std::vector<double> sum(rows, 0.0), count(rows, 0.0);
    for (size_t i = 0; i < f.count(); ++i) {
      const int row = int(std::floor((f.points[3 * i + 1] - surface) / dx));
      if (row >= 0 && row < rows) sum[row] += v->real[3 * i], count[row] += 1;
    }
    for (int row = 0; row < rows; ++row) {
      ASSERT_GT(count[row], 0) << "row " << row;
      const double y = (row + 0.5) * dx, want = U * std::exp(-y / delta) * std::cos(w * t - y / delta);
      const double got = sum[row] / count[row];
      std::printf("t = %.3f s, y = %.4f m (%.2f delta): u = %+.5f m/s, Stokes %+.5f m/s\n", t, y, y / delta, got, want);
      EXPECT_NEAR(got, want, 0.1 * U) << "t " << t << " y " << y;
    }
  }
}

// Straight and stopped-then-resumed runs with a body turning (rotate) give the same bits.
TEST(MovingBodies, ResumeWithAMovingBodyIsBitwise) {
  for (const char* solver : {"wcsph", "dfsph"}) {
    const std::string dir = temp_dir(std::string("bodies_move_resume_") + solver);
    Scene scene = io::load_scene_file(
        piston_scene(dir, "[[body]]\nname = \"paddle\"\nmin = [0.18, 0.02]\nmax = [0.22, 0.06]\nmotion = \"rotate\"\n"
                          "center = [0.2, 0.04]\nangular_velocity = 4.0\n"),
        {"simulation.end_time=0.06", "output.every=0.02", "output.checkpoint_every=0.02",
         std::string("simulation.solver=") + solver});
    test::StraightAndResumed r;
    ASSERT_NO_FATAL_FAILURE(test::run_straight_and_resumed(scene, dir + "/runs", r));
    for (const char* series : {"particles.pvd", "boundary.pvd"}) {
      auto ea = io::PvdSeries::read_pvd(r.straight_dir + "/" + series);
      auto eb = io::PvdSeries::read_pvd(r.resumed_dir + "/" + series);
      ASSERT_EQ(ea.size(), eb.size()) << series;
      for (size_t i = 0; i < ea.size(); ++i)
        EXPECT_EQ(io::read_file(r.straight_dir + "/" + ea[i].file), io::read_file(r.resumed_dir + "/" + eb[i].file))
            << solver << ": " << ea[i].file << " differs";
    }
    EXPECT_EQ(test::read_csv_rows(r.straight_dir + "/bodies.csv"), test::read_csv_rows(r.resumed_dir + "/bodies.csv"))
        << solver;
  }
}

// The shipped scenes with a moving body run end to end (shortened): the particle and boundary series,
// one boundary VTU per frame, bodies.csv with the motion the scene asks for at each frame (the gate's
// table lift, 0.5 a t^2 with a = 30 m/s^2 for t <= 0.05 s; the paddle's angle 3 rad/s t).
TEST(MovingBodies, ShippedGateAndPaddleScenesRunToAPvd) {
  struct Case {
    const char* file;
    double end;
    int column;  // bodies.csv column checked against the formula
    double (*expected)(double t);
  } cases[] = {
      {"scenes/gate_dam_break_2d.toml", 0.04, 3, [](double t) { return 0.5 * 30 * t * t; }},
      {"scenes/rotating_paddle_2d.toml", 0.04, 6, [](double t) { return 3.0 * t; }},
  };
  for (const auto& c : cases) {
    const std::string out = temp_dir(std::string("bodies_shipped_") + fs::path(c.file).stem().string()) + "/run";
    char end[32];
    std::snprintf(end, sizeof end, "%g", c.end);
    auto r = run_cli("run " + test::source_path(c.file) + " -o " + out + " --quiet --set output.every=0.02 --set simulation.end_time=" + end);
    ASSERT_EQ(r.status, 0) << c.file << ": " << r.output;
    auto frames = io::PvdSeries::read_pvd(out + "/particles.pvd");
    auto boundary = io::PvdSeries::read_pvd(out + "/boundary.pvd");
    ASSERT_GE(frames.size(), 3u) << c.file;
    EXPECT_EQ(boundary.size(), frames.size()) << c.file;
    auto rows = test::read_csv_rows(out + "/bodies.csv");
    ASSERT_EQ(rows.size(), frames.size() + 1) << c.file << ": a row per frame and body (one body)";
    for (size_t k = 1; k < rows.size(); ++k) {
      const double t = std::stod(rows[k][0]);
      // the gate's table is linear between rows 0.01 s apart: within a chord of the parabola, a dt^2 / 8
      EXPECT_NEAR(std::stod(rows[k][c.column]), c.expected(t), 30 * 0.01 * 0.01 / 8 + 1e-6) << c.file << " t " << t;
    }
    if (std::string(c.file).find("gate") != std::string::npos) {
      // the water leaves under the gate, not through it: a particle past the gate's far face
      // (x = 0.1606 m) crossed below the gate's bottom, at most y_g = 0.5 a t^2 = 0.024 m by t = 0.04 s,
      // and has risen since at most by sqrt(2 g H) t = 2.39 m/s x 0.04 s (H = 0.292 m, the column)
      io::Frame f = io::read_vtu(out + "/" + frames.back().file);
      const double bound = 0.5 * 30 * c.end * c.end + std::sqrt(2 * 9.81 * 0.292) * c.end;
      int past = 0;
      for (size_t i = 0; i < f.count(); ++i)
        if (f.points[3 * i] > 0.1606) {
          ++past;
          EXPECT_LT(f.points[3 * i + 1], bound) << "particle " << i << " past the gate at y = " << f.points[3 * i + 1];
        }
      std::printf("gate: %d particles past the gate at t = %.2f s\n", past, c.end);
    }
  }
}

// Newton's third law with bodies (issue 19): a tank whose floor and side walls are three static
// [[body]]s, every domain face open (no wall particles, no no-penetration net: the bodies are all the
// fluid meets); a 0.1 m x 0.2 m column collapses in it and hits the far wall. Step by step the
// fluid's momentum change must be the impulse of gravity less that of the force the fluid puts on
// the bodies (Simulation::body_loads, computed on the host from the state, the reaction of the wall
// term): P(t_k) - P(t_{k-1}) = dt_k (M g - sum_b F_b(t_{k-1})) (symplectic Euler integrates the
// accelerations of the state the step starts from), because every fluid-fluid pair force (pressure,
// artificial viscosity) is antisymmetric. Bound: the round-off of the device's float32 (float64)
// force sums, 1e-4 (1e-9) of the gravity impulse M g T. Mass: no particle leaves, none inactive.
TEST_F(MoveBodies, BodyForceIsEqualAndOppositeToTheFluidsMomentumChange) {
  for (bool fp64 : {false, true}) {
    Scene s = io::load_scene_text(
        std::string("[simulation]\ndimension = 2\nend_time = 1.0\nprecision = \"") + (fp64 ? "float64" : "float32") +
            "\"\n[fluid]\nspacing = 0.01\nviscosity_model = \"artificial\"\nartificial_alpha = 0.02\n"
            "[[fluid.box]]\nmin = [0.04, 0.04]\nmax = [0.14, 0.24]\n"
            "[domain]\nmin = [0.0, 0.0]\nmax = [0.38, 0.5]\nopen = [\"-x\", \"+x\", \"-y\", \"+y\"]\n"
            "[[body]]\nname = \"floor\"\nmin = [0.0, 0.0]\nmax = [0.38, 0.04]\n"
            "[[body]]\nname = \"left\"\nmin = [0.0, 0.04]\nmax = [0.04, 0.46]\n"
            "[[body]]\nname = \"right\"\nmin = [0.34, 0.04]\nmax = [0.38, 0.46]\n",
        "<closed body tank>");
    Model m = make_model(s);
    Simulation sim(ctx(), m);
    sim.initialize();
    const uint32_t n = sim.fluid_count();
    ASSERT_EQ(n, 200u);
    const double M = m.mass * n, gy = s.simulation.gravity[1];
    auto momentum = [&](uint32_t& active) {
      io::Frame f = sim.frame(0);
      const auto& v = test::point_array(f, "velocity").real;
      Vec3 P{0, 0, 0};
      for (size_t i = 0; i < f.count(); ++i)
        for (int a = 0; a < 2; ++a) P[a] += m.mass * v[3 * i + a];
      active = uint32_t(f.count());
      return P;
    };
    auto solid_force = [&] {
      Vec3 F{0, 0, 0};
      for (const auto& l : sim.body_loads())
        for (int a = 0; a < 2; ++a) F[a] += l.force[a];
      return F;
    };
    uint32_t active = 0;
    Vec3 P0 = momentum(active), F = solid_force(), impulse{0, 0, 0}, P = P0;
    double worst = 0, peak_force = 0;
    while (sim.time() < 0.15) {
      const double dt = sim.next_dt().dt;
      impulse[0] += -dt * F[0];
      impulse[1] += dt * (M * gy - F[1]);
      sim.step(dt);
      P = momentum(active);
      for (int a = 0; a < 2; ++a) worst = std::max(worst, std::abs(P[a] - P0[a] - impulse[a]));
      F = solid_force();
      peak_force = std::max(peak_force, std::hypot(F[0], F[1]));
    }
    const double T = sim.time(), scale = M * std::abs(gy) * T;
    std::printf("%s: %llu steps to %.3f s: fluid momentum change (%.6f, %.6f) N s/m, impulse of gravity less the "
                "bodies' load (%.6f, %.6f); largest gap %.3g of M g T = %.4f (peak load %.1f N/m)\n",
                fp64 ? "float64" : "float32", (unsigned long long)sim.steps(), T, P[0] - P0[0], P[1] - P0[1],
                impulse[0], impulse[1], worst, scale, peak_force);
    EXPECT_GT(std::abs(P[0] - P0[0]), 0.1 * scale) << "the column is moving";
    EXPECT_LT(worst, (fp64 ? 1e-9 : 1e-4) * scale);
    EXPECT_EQ(active, n) << "no particle left the tank";
    EXPECT_EQ(sim.outflow(), 0u);
  }
}

}  // namespace
}  // namespace vksph
