// engine/probes: the probe passes (sample_probe_points, finish_probes) against a double-precision
// brute-force oracle written from the definitions in the key table (io/scene.cpp, probe.kind and
// probe.height), every kind, with walls, obstacles and a periodic axis; the tank at rest (frame 0 of
// a hydrostatic start: wall pressure probes, the still level, a droplet cloud above the gauge); the
// sampling schedule (probe.every against output.every, resume without a gap or a duplicate row) and
// the scene checks (a probe inside a solid, a force probe on no face).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/probe_layout.h"
#include "engine/simulation.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/oracle_inputs.h"
#include "tests/support/paper_kernels.h"
#include "tests/support/resumed_run.h"
#include "tools/app/run.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The fluid and walls as the oracle sees them, every sum by brute force over all particles.
struct Oracle {
  const Model& m;
  std::vector<Vec3> x, v, wall;
  std::vector<double> rho, p;

  Vec3 separation(const Vec3& a, const Vec3& b) const {
    Vec3 r{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    for (int c = 0; c < m.dimension; ++c)
      if (m.scene.domain.periodic[c]) {
        const double len = m.scene.domain.max[c] - m.scene.domain.min[c];
        r[c] -= len * std::round(r[c] / len);
      }
    return r;
  }
  double w(const Vec3& r) const {
    return test::paper_w(m.scene.simulation.kernel, m.dimension, m.support, std::sqrt(dot3(r, r)));
  }
  // S_f = sum (m / rho0) W, the hydrostatically carried pressure sum, |sum V0 v W|, S_w at x.
  std::array<double, 4> sums(const Vec3& at) const {
    double s = 0, ps = 0, sw = 0;
    Vec3 u{};
    const Vec3 g = m.scene.simulation.gravity;
    for (size_t j = 0; j < x.size(); ++j) {
      Vec3 r = separation(at, x[j]);
      double vw = m.mass / m.scene.fluid.rest_density * w(r);
      s += vw;
      ps += vw * (p[j] + rho[j] * dot3(g, r));
      for (int c = 0; c < 3; ++c) u[c] += vw * v[j][c];
    }
    for (const auto& b : wall) sw += m.boundary_volume * w(separation(at, b));
    return {s, ps, std::sqrt(dot3(u, u)), sw};
  }
  double pressure(const Vec3& at) const {
    auto q = sums(at);
    return q[0] > 0 ? q[1] / q[0] : 0.0;
  }
  double speed(const Vec3& at) const {
    auto q = sums(at);
    return q[0] > 0 ? q[2] / q[0] : 0.0;
  }
  // phi = S_f / (1 - S_w) in [0, 1], 0 where solids fill more than 3/4 of the kernel.
  double fraction(const Vec3& at) const {
    auto q = sums(at);
    return 1 - q[3] > 0.25 ? std::clamp(q[0] / (1 - q[3]), 0.0, 1.0) : 0.0;
  }
  // Height along +y (gravity along -y) from the floor, sampled every spacing/4.
  double height(const Vec3& at, bool integrated) const {
    const double lo = m.scene.domain.min[1], hi = m.scene.domain.max[1];
    const int n = int(std::ceil((hi - lo) / (0.25 * m.spacing) - 1e-9));
    const double dz = (hi - lo) / n;
    std::vector<double> phi(static_cast<size_t>(n), 0.0);
    for (int k = 0; k < n; ++k) phi[size_t(k)] = fraction({at[0], lo + (k + 0.5) * dz, at[2]});
    if (integrated) {
      double sum = 0;
      for (double f : phi) sum += f * dz;
      return sum;
    }
    for (int k = n - 1; k >= 0; --k)
      if (phi[size_t(k)] >= 0.5) {
        double above = k + 1 < n ? phi[size_t(k) + 1] : 0.0;
        return (k + 0.5) * dz + dz * (phi[size_t(k)] - 0.5) / (phi[size_t(k)] - above);
      }
    return 0;
  }
  // The pressure force on a rectangle {x[axis] = c} between lo and hi, n the unit normal (fluid to solid).
  void add_face(Vec3& f, int axis, double c, Vec3 lo, Vec3 hi, double n) const {
    const double step = m.dimension == 2 ? 0.5 * m.spacing : m.spacing;
    int t[2] = {-1, -1}, nt = 0;
    for (int a = 0; a < m.dimension; ++a)
      if (a != axis) t[nt++] = a;
    int cnt[2] = {1, 1};
    for (int k = 0; k < nt; ++k) cnt[k] = std::max(1, int(std::lround((hi[t[k]] - lo[t[k]]) / step)));
    double dA = (hi[t[0]] - lo[t[0]]) / cnt[0] * (nt > 1 ? (hi[t[1]] - lo[t[1]]) / cnt[1] : 1.0);
    for (int j = 0; j < cnt[1]; ++j)
      for (int i = 0; i < cnt[0]; ++i) {
        Vec3 q{};
        q[axis] = c;
        q[t[0]] = lo[t[0]] + (i + 0.5) * (hi[t[0]] - lo[t[0]]) / cnt[0];
        if (nt > 1) q[t[1]] = lo[t[1]] + (j + 0.5) * (hi[t[1]] - lo[t[1]]) / cnt[1];
        f[axis] += pressure(q) * dA * n;
      }
  }
};

Oracle oracle_of(const Model& m, const io::Frame& f) {
  Oracle o{m, {}, {}, {}, {}, {}};
  const auto& v = test::point_array(f, "velocity").real;
  for (size_t i = 0; i < f.count(); ++i) {
    o.x.push_back({f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]});
    o.v.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
  }
  o.rho = test::point_array(f, "density").real;
  o.p = test::point_array(f, "pressure").real;
  // particles that left the domain are not fluid any more
  const auto& active = test::point_array(f, "active").integer;
  for (size_t i = f.count(); i-- > 0;)
    if (!active[i]) {
      o.x.erase(o.x.begin() + long(i)), o.v.erase(o.v.begin() + long(i));
      o.rho.erase(o.rho.begin() + long(i)), o.p.erase(o.p.begin() + long(i));
    }
  for (const auto& b : make_boundary(m).position) o.wall.push_back(b);
  return o;
}

// A scene with one probe of every kind and definition: at random points, one a quarter spacing from
// the floor, one in front of the obstacle, one dry, a force on the floor and one on the obstacle.
Scene oracle_scene(int dim, Precision prec, bool walls, bool periodic, Vec3 offset, const std::string& solver) {
  Scene s;
  s.source = "probe oracle";
  s.simulation.dimension = dim;
  s.simulation.solver = solver_id(solver);
  s.simulation.precision = prec;
  s.simulation.gravity = {0, -9.81, 0};
  s.fluid.spacing = 0.02;
  s.fluid.speed_of_sound = 20;
  s.fluid.hydrostatic_start = false;
  s.time_step.mode = TimeStepMode::fixed;
  s.time_step.dt = 1e-3;
  auto at = [&](double x, double y, double z) { return Vec3{offset[0] + x, offset[1] + y, dim == 3 ? offset[2] + z : 0.0}; };
  s.domain.min = at(0, 0, 0);
  s.domain.max = at(0.4, 0.4, 0.24);
  s.domain.boundary = walls ? BoundaryMode::particles : BoundaryMode::reflect;
  s.domain.periodic = {periodic, false, false};
  FluidBox b;
  b.min = at(0, 0, 0);
  b.max = at(0.2, 0.2, 0.24);
  s.fluid.boxes.push_back(b);
  s.obstacles.push_back({at(0.33, 0, 0.08), at(0.38, 0.08, 0.16)});
  s.output.every = 1;
  s.output.fields = {"active"};
  s.simulation.end_time = 1;
  auto probe = [&](std::string name, ProbeKind k, Vec3 x, HeightDefinition h = HeightDefinition::threshold) {
    Probe p;
    p.name = std::move(name), p.kind = k, p.position = x, p.height = h;
    s.probes.push_back(p);
  };
  probe("p_mid", ProbeKind::pressure, at(0.1, 0.07, 0.1));
  probe("p_floor", ProbeKind::pressure, at(0.13, 0.005, 0.12));
  probe("p_obstacle", ProbeKind::pressure, at(0.325, 0.03, 0.1));
  probe("p_dry", ProbeKind::pressure, at(0.38, 0.38, 0.2));
  probe("speed", ProbeKind::velocity, at(0.05, 0.1, 0.05));
  probe("level", ProbeKind::height, at(0.1, 0.3, 0.1));
  probe("depth", ProbeKind::height, at(0.07, 0.0, 0.13), HeightDefinition::integrated);
  probe("floor", ProbeKind::force, at(0.1, 0.0, 0.1));
  probe("box", ProbeKind::force, at(0.35, 0.08, 0.1));
  return s;
}

// n particles: a jittered, compressed lattice in the fluid box, or all inside one grid cell
// (the cell [0.08, 0.12)).
const test::CloudShape kCloud{.row = 17, .pitch = 0.9, .jitter = 0.3, .cell_offset = 0.081, .cell_width = 0.035,
                              .speed = {1.0, 1.0, 1.0}};

// What every probe of oracle_scene should read, per column of probes.csv.
std::vector<double> expected(const Scene& s, const Oracle& o) {
  std::vector<double> out;
  const int d = s.simulation.dimension;
  const auto& dom = s.domain;
  for (const auto& p : s.probes) {
    switch (p.kind) {
      case ProbeKind::pressure: out.push_back(o.pressure(p.position)); break;
      case ProbeKind::velocity: out.push_back(o.speed(p.position)); break;
      case ProbeKind::height: out.push_back(o.height(p.position, p.height == HeightDefinition::integrated)); break;
      case ProbeKind::force: {
        Vec3 f{};
        if (p.name == "floor") {
          o.add_face(f, 1, dom.min[1], dom.min, dom.max, -1.0);
        } else {
          const auto& b = s.obstacles[0];
          for (int a = 0; a < d; ++a) {
            if (b.min[a] > dom.min[a] || dom.periodic[a]) o.add_face(f, a, b.min[a], b.min, b.max, 1.0);
            if (b.max[a] < dom.max[a] || dom.periodic[a]) o.add_face(f, a, b.max[a], b.min, b.max, -1.0);
          }
        }
        for (int a = 0; a < d; ++a) out.push_back(f[a]);
        break;
      }
    }
  }
  return out;
}

}  // namespace

// Every kind against the oracle: 0, 1, 7, 301 particles and 40 in one cell, negative coordinates,
// walls or reflecting faces, a periodic x axis, 2D and 3D, float64 and float32; after set-up and,
// for PCISPH (whose pressures lag the re-sort), after a step.
TEST_F(GpuTest, ProbePassesMatchTheBruteForceOracle) {
  int cases = 0;
  for (int dim : {2, 3})
    for (Precision prec : {Precision::float64, Precision::float32})
      for (auto [walls, periodic] : {std::pair{true, false}, std::pair{false, false}, std::pair{true, true}})
        for (auto [n, one_cell, offset] : {std::tuple{0u, false, Vec3{}}, std::tuple{1u, false, Vec3{}},
                                           std::tuple{7u, false, Vec3{-3.7, -1.1, -0.6}},
                                           std::tuple{301u, false, Vec3{-3.7, -1.1, -0.6}}, std::tuple{40u, true, Vec3{}}}) {
          if (prec == Precision::float64 && !ctx().info().float64) continue;
          const bool fp64 = prec == Precision::float64;
          for (const char* solver : {"wcsph", "pcisph"}) {
            if (std::string(solver) == "pcisph" && (n != 301 || periodic)) continue;
            Scene s = oracle_scene(dim, prec, walls, periodic, offset, solver);
            Model m = make_model(s);
            // PCISPH steps the scene's own lattice (a compressed random cloud would blow up in one step)
            ParticleSet ps = std::string(solver) == "pcisph" ? make_fluid(m) : test::oracle_cloud(m, n, one_cell, 13 * n + uint32_t(dim), kCloud);
            if (std::string(solver) == "pcisph")
              for (auto& v : ps.velocity) v = {0.1, -0.2, 0.0};
            Simulation sim(ctx(), m, false, &ps);
            sim.initialize();
            if (std::string(solver) == "pcisph") sim.step(1e-4);
            const std::string what = std::to_string(dim) + "D " + (fp64 ? "f64 " : "f32 ") + (walls ? "walls " : "reflect ") +
                                     (periodic ? "periodic x " : "") + std::to_string(n) + (one_cell ? " in one cell " : " ") +
                                     solver;
            auto got = sim.measure_probes();
            auto want = expected(s, oracle_of(m, sim.frame(0)));
            auto cols = probe_columns(s);
            ASSERT_EQ(got.size(), want.size()) << what;
            // float32: sums of ~50 terms of 1e3 Pa; a level sits where phi crosses 1/2 between two points
            for (size_t c = 0; c < got.size(); ++c) {
              const double scale = cols[c].rfind("level", 0) == 0 || cols[c].rfind("depth", 0) == 0 ? 0.1 : std::abs(want[c]) + 1.0;
              EXPECT_NEAR(got[c], want[c], (fp64 ? 1e-9 : 3e-4) * scale) << what << " column " << cols[c];
            }
            if (n == 301 && !one_cell) {
              EXPECT_NE(want[0], 0.0) << what << ": the mid probe is wetted";
              EXPECT_GT(want[5], 0.05) << what << ": the level is above the floor";
            }
            EXPECT_EQ(want[3], 0.0) << what << ": a dry probe reads 0";
            ++cases;
          }
        }
  EXPECT_GE(cases, 40);
}

// Tank at rest as an instrument sees it: the lattice of still water 0.4 m deep with the hydrostatic
// pressure p = rho0 g (0.4 - y) written into the run's pressure field (frame 0 of a run is not yet that
// field beside the walls, and settling is a validation test: tests/validation/test_probe_instruments.cpp).
// Wall sensors 0.25-1 spacings from the side wall at several depths read rho0 g depth within 3 %, a
// gauge reads the still level within 0.2 spacings with either definition, the floor carries the water's
// weight (per metre, 2D), and a cloud of droplets above the gauge leaves the threshold level unchanged.
TEST_F(GpuTest, TankAtRestWallPressureLevelAndSpray) {
  Scene s;
  s.source = "tank at rest";
  s.simulation.dimension = 2;
  s.fluid.spacing = 0.01;
  s.domain.min = {0, 0, 0};
  s.domain.max = {0.5, 0.5, 0};
  FluidBox b;
  b.max = {0.5, 0.4, 0};
  s.fluid.boxes.push_back(b);
  s.simulation.end_time = 1;
  const double depths[] = {0.05, 0.15, 0.25, 0.35};
  const double offsets[] = {0.25, 0.5, 1.0};
  for (double d : depths)
    for (double off : offsets) {
      Probe p;
      p.name = "p" + std::to_string(s.probes.size());
      p.position = {off * 0.01, 0.4 - d, 0};
      s.probes.push_back(p);
    }
  for (auto h : {HeightDefinition::threshold, HeightDefinition::integrated}) {
    Probe p;
    p.name = h == HeightDefinition::threshold ? "level" : "depth";
    p.kind = ProbeKind::height, p.height = h, p.position = {0.25, 0.1, 0};
    s.probes.push_back(p);
  }
  Probe f;
  f.name = "floor", f.kind = ProbeKind::force, f.position = {0.25, 0, 0};
  s.probes.push_back(f);
  Model m = make_model(s);
  ParticleSet ps = make_fluid(m);
  const size_t still = ps.size();
  // p = rho0 g (0.4 - y) at every particle, in the run's (sorted) order
  auto hydrostatic = [](Simulation& sim) {
    const uint32_t n = sim.fluid_count();
    auto x = sim.fluid_buffers().position.read<float>(4ull * n);
    std::vector<float> p(n);
    for (uint32_t i = 0; i < n; ++i) p[i] = float(std::max(0.0, 1000 * 9.81 * (0.4 - x[4 * i + 1])));
    const_cast<gpu::Buffer&>(sim.fields()["pressure"]).upload(p.data(), 4ull * n);  // the test's field
  };
  Simulation sim(ctx(), m, false, &ps);
  sim.initialize();
  hydrostatic(sim);
  auto v = sim.measure_probes();
  size_t k = 0;
  for (double d : depths)
    for (double off : offsets) {
      const double want = 1000 * 9.81 * d;
      EXPECT_NEAR(v[k], want, 0.03 * want) << "depth " << d << " m, " << off << " spacings from the wall";
      ++k;
    }
  const double level = v[k], depth = v[k + 1];
  EXPECT_NEAR(level, 0.4, 0.2 * 0.01) << "threshold level";
  EXPECT_NEAR(depth, 0.4, 0.2 * 0.01) << "integrated depth";
  EXPECT_NEAR(v[k + 2], 0.0, 1e-9);
  EXPECT_NEAR(v[k + 3], -1000 * 9.81 * 0.4 * 0.5, 0.03 * 1000 * 9.81 * 0.4 * 0.5) << "floor force = weight";
  k = 0;
  for (double d : depths)
    for (double off : offsets) std::printf("depth %.2f m, %.2f spacings from the wall: %.1f Pa (%.1f)\n", d, off, v[k++], 1000 * 9.81 * d);
  std::printf("still level: threshold %.5f m, integrated %.5f m (0.4 m); floor force %.2f N/m (weight %.2f)\n", level,
              depth, v[k + 3], -1000 * 9.81 * 0.2);

  // droplets 2-4 spacings apart, 1.5-6 spacings above the surface, over the gauge
  ParticleSet spray = ps;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j) {
      spray.position.push_back({0.25 + (i - 2) * 0.025 + 0.004 * u(rng), 0.415 + j * 0.02 + 0.004 * u(rng), 0});
      spray.velocity.push_back({0.5, -0.5, 0});
    }
  Simulation wet(ctx(), m, false, &spray);
  wet.initialize();
  hydrostatic(wet);
  auto w = wet.measure_probes();
  std::printf("with %zu droplets over the gauge: threshold %.5f m, integrated %.5f m\n", spray.size() - still, w[k], w[k + 1]);
  EXPECT_NEAR(w[k], level, 0.02 * 0.01) << "spray above the surface is not water (threshold)";
  EXPECT_GT(w[k + 1] - depth, 0.1 * 0.01) << "the integrated depth counts the droplets (why threshold is the default)";
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scene sampling_scene(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"simulation.end_time=0.1", "output.every=0.05", "output.checkpoint_every=0.02",
                                   "probe[0].name=\"p\"", "probe[0].position=[0.02,0.003]",
                                   "probe[1].name=\"h\"", "probe[1].kind=\"height\"", "probe[1].position=[0.05,0.0]",
                                   "probe[2].name=\"f\"", "probe[2].kind=\"force\"", "probe[2].position=[0.05,0.0]"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return io::load_scene_file(test::source_path("tests/scenes/tiny_2d.toml"), sets);
}

}  // namespace

// probe.every is independent of output.every: probes at 1 ms with frames at 50 ms give one row per
// millisecond and, at the frame times, exactly what probes at 50 ms give (probes do not change the
// time steps); the frames are the same bytes.
TEST(ProbeSampling, FastProbesAgreeWithFrameRateProbesAtTheFrameTimes) {
  const std::string base = test::temp_dir("probe_sampling");
  RunOptions slow, fast;
  slow.scene = sampling_scene({});
  slow.out_dir = base + "/slow";
  fast.scene = sampling_scene({"probe[0].every=0.001", "probe[1].every=0.001", "probe[2].every=0.001"});
  fast.out_dir = base + "/fast";
  RunResult a = run_simulation(slow), b = run_simulation(fast);
  ASSERT_EQ(a.exit_code, 0) << a.message;
  ASSERT_EQ(b.exit_code, 0) << b.message;
  EXPECT_EQ(a.steps, b.steps);
  auto rows_a = test::read_csv_rows(slow.out_dir + "/probes.csv"), rows_b = test::read_csv_rows(fast.out_dir + "/probes.csv");
  ASSERT_EQ(rows_a.size(), 1u + 3u);    // header, t = 0, 0.05, 0.1
  ASSERT_EQ(rows_b.size(), 1u + 101u);  // header, t = 0, 0.001, ..., 0.1
  EXPECT_EQ(rows_a[0], (std::vector<std::string>{"t", "p", "h", "f_x", "f_y"}));
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(rows_a[1 + k], rows_b[1 + 50 * k]) << "frame time " << k * 0.05;
  for (size_t k = 0; k <= 100; ++k) EXPECT_NEAR(std::stod(rows_b[1 + k][0]), k * 0.001, 1e-12);
  EXPECT_EQ(read_text(slow.out_dir + "/particles/frame_000002.vtu"), read_text(fast.out_dir + "/particles/frame_000002.vtu"));
  // the pressure probe is wetted, the water pushes the floor down
  EXPECT_GT(std::stod(rows_b[50][1]), 0.0);
  EXPECT_EQ(std::stod(rows_b[50][3]), 0.0);
  EXPECT_LT(std::stod(rows_b[50][4]), 0.0);
}

// The ring holds 256 sampled steps: 301 steps sampled at every step and read once give the same rows
// as the same steps read after each one; a sample time between two steps is the straight line between
// their samples.
TEST_F(GpuTest, ProbeRingReadInBatchesGivesTheSameRows) {
  Scene s = sampling_scene({"probe[0].every=0.00005", "time_step.mode=\"fixed\"", "time_step.dt=0.00012"});
  Model m = make_model(s);
  std::vector<ProbeRow> rows[2];
  std::vector<std::vector<double>> at_steps;  // the state after each step, measured outside the schedule
  for (int k = 0; k < 2; ++k) {
    Simulation sim(ctx(), m);
    sim.initialize();
    for (int i = 0; i < 301; ++i) {
      sim.step(1.2e-4);
      if (k == 1) {
        for (auto& r : sim.take_probe_rows()) rows[1].push_back(r);
        at_steps.push_back(sim.measure_probes());
      }
    }
    if (k == 0) rows[0] = sim.take_probe_rows();
  }
  ASSERT_EQ(rows[0].size(), rows[1].size());
  EXPECT_EQ(rows[0].size(), size_t(std::floor(301 * 1.2e-4 / 5e-5)) + 1);
  for (size_t r = 0; r < rows[0].size(); ++r) {
    EXPECT_EQ(rows[0][r].t, rows[1][r].t);
    for (size_t c = 0; c < rows[0][r].values.size(); ++c)
      if (!std::isnan(rows[1][r].values[c])) EXPECT_EQ(rows[0][r].values[c], rows[1][r].values[c]) << r << " " << c;
  }
  // the row at t = 0.0061 (122) lies between steps 50 (t = 0.006) and 51, at 0.0001 / 0.00012 of the way
  const double w = (0.0061 - 50 * 1.2e-4) / 1.2e-4;
  const double want = at_steps[49][0] + w * (at_steps[50][0] - at_steps[49][0]);
  EXPECT_NEAR(rows[0][122].values[0], want, 1e-4 * (std::abs(want) + 1));
}

// A run stopped between output and probe times and resumed writes the same probes.csv, byte for byte,
// as a straight run: no gap, no duplicate row. Two probes at different rates leave nan in the other's
// rows.
TEST(ProbeSampling, ResumeContinuesProbesCsvWithoutGapOrDuplicate) {
  test::StraightAndResumed r;
  ASSERT_NO_FATAL_FAILURE(test::run_straight_and_resumed(
      sampling_scene({"probe[0].every=0.0007", "probe[1].every=0.003", "probe[2].every=0.003", "simulation.solver=\"pcisph\""}),
      test::temp_dir("probe_resume"), r));
  const std::string want = read_text(r.straight_dir + "/probes.csv");
  EXPECT_EQ(read_text(r.resumed_dir + "/probes.csv"), want);
  auto rows = test::read_csv_rows(r.straight_dir + "/probes.csv");
  // t = 0.0007 k (143 of them up to 0.1) and 0.003 k (34), 0 and 0.021, 0.042, ... shared
  EXPECT_EQ(rows.size(), 1u + 143u + 34u - 5u);
  EXPECT_EQ(rows[2][2], "nan");
  for (size_t r = 2; r < rows.size(); ++r) EXPECT_LT(std::stod(rows[r - 1][0]), std::stod(rows[r][0]));
}

// Bad probes are refused with file:line:col: inside an obstacle, a force probe on no face or on a
// corner, a height definition on another kind; vksph check lists the probes.
TEST(ProbeScene, RefusesAProbeInsideASolidAndAForceProbeOnNoFace) {
  const std::string dir = test::temp_dir("probe_scene");
  auto load = [&](const std::string& probe) -> std::string {
    std::string text = read_text(test::source_path("tests/scenes/tiny_2d.toml")) +
                       "\n[[obstacle.box]]\nmin = [0.15, 0.0]\nmax = [0.18, 0.05]\n\n[[probe]]\nname = \"q\"\n" + probe;
    std::ofstream(dir + "/s.toml") << text;
    try {
      io::load_scene_file(dir + "/s.toml", {});
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  std::string e = load("position = [0.16, 0.02]\n");
  const std::string text = read_text(dir + "/s.toml");
  const std::string line = std::to_string(std::count(text.begin(), text.end(), '\n'));  // the last line
  EXPECT_NE(e.find("s.toml:" + line + ":12"), std::string::npos) << e;
  EXPECT_NE(e.find("inside obstacle.box[0]"), std::string::npos) << e;
  EXPECT_EQ(load("position = [0.15, 0.02]\n"), "") << "a sensor on the box's face is allowed";
  e = load("kind = \"force\"\nposition = [0.1, 0.1]\n");
  EXPECT_NE(e.find("on no wall face"), std::string::npos) << e;
  EXPECT_EQ(load("kind = \"force\"\nposition = [0.16, 0.02]\n"), "");
  EXPECT_EQ(load("kind = \"force\"\nposition = [0.1, 0.2]\n"), "") << "the top face";
  e = load("kind = \"force\"\nposition = [0.0, 0.0]\n");
  EXPECT_NE(e.find("two wall faces"), std::string::npos) << e;
  e = load("height = \"integrated\"\nposition = [0.1, 0.1]\n");
  EXPECT_NE(e.find("applies to kind = \"height\" only"), std::string::npos) << e;
  // vksph check refuses it the same way (exit 2) and lists valid probes with their rate and cost
  auto r = test::run_cli("check " + dir + "/s.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  load("kind = \"force\"\nposition = [0.15, 0.02]\nevery = 0.001\n");
  r = test::run_cli("check " + dir + "/s.toml");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("force    at (0.15, 0.02), every 0.001 s (1000 per s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("probe passes:  sample_probe_points finish_probes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("% of one compute_density"), std::string::npos) << r.output;
}
