// Stability at the extremes (issue #9; ctest -L extremes, about a minute on lavapipe). Every case
// states what it expects: the run stays stable (the adaptive step absorbs it), or the guard stops it
// cleanly: exit 1, one message naming step, time, pass (and the particle when one is to blame), every
// earlier frame readable. Never a crash, a hang, a NaN written as data, or output that says nothing.
// And each asserts physics (issue #16 item 12): every active particle inside the domain in every frame;
// a stable run loses no particle (its mass is kept) and gains no energy beyond the column's initial
// elastic energy (E = kinetic + gravitational from the frames, in double precision, within 1 % of the
// larger of the initial kinetic energy and M g H); a stopped run names the pass the physics blames (the
// density error: compute_density; PCISPH's loop: pcisph_correct_pressure); two particles do not pass
// (case 6, with fluid.artificial_pressure: issue #16 item 5).
// Tiny 2D scenes (tens to hundreds of particles, 0.05 s) keep the suite short.
// Case 15 (the 100 000-step hydrostatic tank, ~17 minutes) is in tests/extremes/test_long_run.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>

#include "tools/app/run.h"
#include "io/pvd.h"
#include "io/run_dir.h"
#include "io/scene.h"
#include "io/vtu.h"
#include "engine/model.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::temp_dir;

namespace {

enum class Expect { stable, guard_stops };

// 10 x 10 particles at 0.01 m in a 0.2 m tank, 0.05 s, 5 frames; the overrides make the case.
const char* kTank = R"(
[simulation]
dimension = 2
end_time = 0.05

[fluid]
spacing = 0.01

[[fluid.box]]
min = [0.0, 0.0]
max = [0.1, 0.1]

[domain]
min = [0.0, 0.0]
max = [0.2, 0.2]

[output]
every = 0.01
)";

struct Outcome {
  RunResult run;
  std::string dir;
  size_t frames = 0;
  double last_max_speed = 0;
  size_t outside = 0;        // active particles outside the domain, over every frame
  size_t inactive = 0;       // particles flagged lost (active = 0) in the last frame
  double energy_gain = 0;    // max over frames of E - E0 - elastic0, over the energy scale (below)
  std::vector<std::vector<double>> x;  // per frame: x of each particle by id (2 particles or fewer)
  std::vector<std::vector<double>> vx; // per frame: v_x of each particle by id (2 particles or fewer)
};

// Runs, then checks what every case must hold whatever it expects: exit 0 or 1 (never 2 for a
// valid scene), every frame in the PVD readable with finite points and arrays, run.json's status
// agreeing with the exit status.
Outcome run_case(const std::string& name, const std::string& toml, const std::vector<std::string>& sets) {
  Outcome o;
  RunOptions opt;
  std::vector<std::string> all = sets;
  all.push_back("output.fields=[\"active\"]");
  opt.scene = io::load_scene_text(toml, name + ".toml", all);
  opt.out_dir = o.dir = temp_dir("extremes_" + name);
  o.run = run_simulation(opt);
  EXPECT_TRUE(o.run.exit_code == 0 || o.run.exit_code == 1) << name << ": exit " << o.run.exit_code << ": " << o.run.message;
  auto entries = io::PvdSeries::read_pvd(o.dir + "/particles.pvd");
  EXPECT_GE(entries.size(), 1u) << name << ": frame 0 at least";
  // E = sum m (|v|^2 / 2 - g . (x - domain.min)) from each frame in double precision; the column's
  // elastic energy at frame 0, sum m e(rho), e = int_rho0^rho p / rho^2 (Tait, p >= 0), is the one
  // store a conservative run can draw on; scale: the larger of E0's kinetic part and M |g| H.
  const Model model = make_model(opt.scene);
  const Scene& sc = model.scene;
  const int dim = model.dimension;
  const double rho0 = sc.fluid.rest_density, B = model.eos_stiffness, m = model.mass;
  double e0 = 0, elastic0 = 0, scale = 0;
  for (size_t fi = 0; fi < entries.size(); ++fi) {
    const auto& e = entries[fi];
    io::Frame f = io::read_vtu(o.dir + "/" + e.file);
    const auto* vel = &vksph::test::point_array(f, "velocity").real;
    const auto* rho = &vksph::test::point_array(f, "density").real;
    const io::PointArray* active = f.find("active");
    double energy = 0, kinetic = 0;
    size_t inactive = 0;
    for (size_t i = 0; i < f.count(); ++i) {
      bool on = !active || (active->real.empty() ? active->integer[i] != 0 : active->real[i] != 0);
      inactive += !on;
      for (int a = 0; a < dim && on; ++a) {
        double x = f.points[3 * i + a], lo = sc.domain.min[a], hi = sc.domain.max[a], tol = 1e-6 * (hi - lo) + 1e-9;
        if (x < lo - tol || x > hi + tol) ++o.outside;
      }
      double v2 = 0;
      for (int a = 0; a < 3; ++a) v2 += (*vel)[3 * i + a] * (*vel)[3 * i + a];
      kinetic += 0.5 * m * v2;
      energy += 0.5 * m * v2;
      for (int a = 0; a < dim; ++a) energy -= m * sc.simulation.gravity[a] * (f.points[3 * i + a] - sc.domain.min[a]);
      if (fi == 0 && (*rho)[i] > rho0 && sc.fluid.eos == Eos::tait)
        elastic0 += m * B * (std::pow((*rho)[i] / rho0, 6) / (6 * rho0) + 1 / (*rho)[i] - 7 / (6 * rho0));
    }
    if (fi == 0) {
      e0 = energy;
      double g = std::hypot(sc.simulation.gravity[0], sc.simulation.gravity[1], sc.simulation.gravity[2]);
      scale = std::max(kinetic, m * double(f.count()) * g * model.fluid_height);
    }
    if (scale > 0) o.energy_gain = std::max(o.energy_gain, (energy - e0 - elastic0) / scale);
    o.inactive = inactive;
    if (f.count() <= 2) {
      std::vector<double> xs(f.count()), vs(f.count());
      const auto& ids = vksph::test::point_array(f, "id");
      for (size_t i = 0; i < f.count(); ++i) {
        const size_t k = size_t(ids.integer.empty() ? ids.real[i] : double(ids.integer[i]));
        xs[k] = f.points[3 * i];
        vs[k] = (*vel)[3 * i];
      }
      o.x.push_back(xs);
      o.vx.push_back(vs);
    }
    size_t bad = 0;
    for (double x : f.points) bad += !std::isfinite(x);
    for (const auto& a : f.arrays)
      for (double x : a.real) bad += !std::isfinite(x);
    EXPECT_EQ(bad, 0u) << name << ": non-finite values written in " << e.file;
    double vmax = 0;
    for (const auto& a : f.arrays)
      if (a.name == "velocity")
        for (size_t i = 0; i < f.count(); ++i)
          vmax = std::max(vmax, std::hypot(a.real[3 * i], a.real[3 * i + 1], a.real[3 * i + 2]));
    o.last_max_speed = vmax;
  }
  o.frames = entries.size();
  auto info = io::read_run_json(o.dir);
  std::string status = info.value("status", "");
  if (o.run.exit_code == 0) EXPECT_EQ(status, "completed") << name;
  if (o.run.exit_code == 1) EXPECT_EQ(status.rfind("failed", 0), 0u) << name << ": " << status;
  std::printf("[%s] exit %d, %llu steps, t = %.4g s, %zu frames, max|v| %.3g m/s, energy gain %+.3g of the scale, "
              "%zu outside, %zu lost%s%s\n", name.c_str(),
              o.run.exit_code, (unsigned long long)o.run.steps, o.run.simulated_time, o.frames, o.last_max_speed,
              o.energy_gain, o.outside, o.inactive, o.run.message.empty() ? "" : ": ", o.run.message.c_str());
  EXPECT_EQ(o.outside, 0u) << name << ": every active particle stays inside the domain";
  return o;
}

// The expectation of a case. A stable run keeps every particle (none lost: the fluid's mass is kept) and
// gains no energy beyond the column's initial elastic energy plus `energy_tolerance` of the energy
// scale (kinetic at t = 0, or M g H) over its frames. A stopped run names step, time and `pass`.
void expect(const Outcome& o, Expect e, double end_time = 0.05, const std::string& pass = "compute_density",
            double energy_tolerance = 0.01) {
  if (e == Expect::stable) {
    EXPECT_EQ(o.run.exit_code, 0) << o.run.message;
    EXPECT_NEAR(o.run.simulated_time, end_time, 1e-9);
    EXPECT_EQ(o.frames, size_t(std::lround(end_time / 0.01)) + 1);
    EXPECT_EQ(o.inactive, 0u) << "no particle lost: the fluid's mass is kept";
    EXPECT_LE(o.energy_gain, energy_tolerance) << "energy gained beyond the initial elastic energy";
  } else {
    EXPECT_EQ(o.run.exit_code, 1) << "expected the guard to stop the run";
    const std::string& m = o.run.message;
    EXPECT_TRUE(std::regex_search(m, std::regex("at step [0-9]+, t = [-0-9.e+]+ s"))) << m;
    EXPECT_NE(m.find(" in pass " + pass), std::string::npos) << m;
  }
}

}  // namespace

// 1. Fixed dt ten times the CFL limit (c = 14 m/s, h = 0.01 m: cfl h / c = 2.9e-4 s): the density
// error runs away within a few steps and the guard stops the run.
TEST(Extremes, FixedDtTenTimesCfl) {
  auto o = run_case("fixed_dt_10x_cfl", kTank, {"time_step.mode=\"fixed\"", "time_step.dt=2.9e-3"});
  expect(o, Expect::guard_stops);
}

// 2. Adaptive with cfl = 1.0 (the largest allowed): stable, the step stays below the acoustic limit.
TEST(Extremes, AdaptiveCflOne) {
  auto o = run_case("cfl_1", kTank, {"time_step.cfl=0.99999"});
  expect(o, Expect::stable);
}

// 3. Speed of sound x0.1 (1.4 m/s; the tank compresses beyond the guard's 20 %) and x10 (140 m/s:
// ten times more steps, stable).
TEST(Extremes, SpeedOfSoundTenthAndTenfold) {
  auto slow = run_case("sound_x0.1", kTank, {"fluid.speed_of_sound=1.4"});
  expect(slow, Expect::guard_stops);
  auto fast = run_case("sound_x10", kTank, {"fluid.speed_of_sound=140.0"});
  expect(fast, Expect::stable);
}

// 4. Viscosity 0 (no viscosity pass) and nu = 1 m^2/s (the viscous step limit takes over): stable.
TEST(Extremes, ViscosityZeroAndOne) {
  auto inviscid = run_case("viscosity_0", kTank, {"fluid.viscosity=0.0"});
  expect(inviscid, Expect::stable);
  auto thick = run_case("viscosity_1", kTank, {"fluid.viscosity=1.0", "fluid.viscosity_model=\"laminar\""});
  expect(thick, Expect::stable);
  EXPECT_LT(thick.last_max_speed, 0.05) << "a fluid a million times more viscous than water barely moves";
}

// 5. One particle: falls onto the floor's wall particles and stays in the domain.
TEST(Extremes, OneParticle) {
  auto o = run_case("one_particle", kTank, {"fluid.box[0].min=[0.09, 0.09]", "fluid.box[0].max=[0.1, 0.1]",
                                            "fluid.speed_of_sound=14.0"});
  EXPECT_EQ(o.run.fluid_particles, 1u);
  expect(o, Expect::stable);
}

// 6. Two particles head-on at 1 m/s without gravity or viscosity (the tank's default: no viscosity pass).
// A lone particle's density is m W(0) = 0.45 rho0 and two together reach at most 0.9 rho0, so the Tait
// pressure, clamped at 0 below rho0, never pushes: without more they pass through one another unchanged
// (measured: x 0.055 -> 0.135 m and 0.145 -> 0.065 m from t = 0 to 0.08 s, at 1 m/s throughout). Issue #16
// item 5: they must not pass. fluid.artificial_pressure = 0.2 (Monaghan 2000's artificial pressure as a
// repulsive core inside dx, R = eps B / rho0^2 constant: a pair potential U >= 0, zero beyond dx) keeps
// them apart. The physical bounds asserted: momentum stays 0 (v0 = -v1: no external force along x);
// the kinetic energy never exceeds its start (the core's U >= 0 is the only other store, 0 at the
// start), so |v| <= 1 m/s within the energy tolerance (1 %: |v| <= 1.005); and, energy conserved with
// nothing to dissipate it, the pair leaves as it came: at t = 0.08 s each recedes at 1 m/s within 2 %
// (measured: they turn 0.855 dx apart and leave at 1.0045 m/s, +0.9 % kinetic energy from the time step;
// 3D: 1.0022 m/s).
void expect_bounce(const Outcome& o, const std::string& name) {
  ASSERT_EQ(o.x.size(), 9u);
  for (size_t f = 0; f < o.x.size(); ++f) {
    std::printf("%s frame %zu: x %.5f %.5f m, v_x %+.5f %+.5f m/s\n", name.c_str(), f, o.x[f][0], o.x[f][1],
                o.vx[f][0], o.vx[f][1]);
    EXPECT_LT(o.x[f][0], o.x[f][1]) << "frame " << f << ": the particles passed through one another";
    EXPECT_NEAR(o.vx[f][0] + o.vx[f][1], 0.0, 1e-6) << "frame " << f << ": momentum stays 0";
    EXPECT_LE(std::abs(o.vx[f][0]), std::sqrt(1.01)) << "frame " << f << ": no kinetic energy gained";
  }
  EXPECT_NEAR(o.vx.back()[0], -1.0, 0.02) << "the pair bounces back elastically";
  EXPECT_NEAR(o.vx.back()[1], 1.0, 0.02);
}

TEST(Extremes, TwoParticlesHeadOn) {
  std::vector<std::string> pair = {"simulation.gravity=[0.0, 0.0]", "fluid.speed_of_sound=20.0", "simulation.end_time=0.08",
                                   "fluid.box[0]={min=[0.05, 0.1], max=[0.06, 0.11], velocity=[1.0, 0.0]}",
                                   "fluid.box[1]={min=[0.14, 0.1], max=[0.15, 0.11], velocity=[-1.0, 0.0]}"};
  // the control: without the core nothing acts and they pass through one another unchanged
  auto bare = run_case("two_head_on_bare", kTank, pair);
  ASSERT_EQ(bare.x.size(), 9u);
  EXPECT_GT(bare.x.back()[0], bare.x.back()[1]) << "without fluid.artificial_pressure the pair passes";
  pair.push_back("fluid.artificial_pressure=0.2");
  auto o = run_case("two_head_on", kTank, pair);
  EXPECT_EQ(o.run.fluid_particles, 2u);
  expect(o, Expect::stable, 0.08);
  expect_bounce(o, "two_head_on");
}

// 7. All particles in one grid cell (support = 12 spacings: the 10 x 10 block spans less than one
// cell): every particle sees every other; stable.
TEST(Extremes, AllParticlesInOneCell) {
  auto o = run_case("one_cell", kTank, {"fluid.support=12.0", "domain.max=[0.24, 0.24]"});
  expect(o, Expect::stable);
}

// 8. Initial overlap: a second block shifted by half a spacing into the first (local density about
// twice rho0): the guard stops the run at once, naming the particle.
TEST(Extremes, InitialOverlapHalfSpacing) {
  auto o = run_case("overlap_half_spacing", kTank,
                    {"fluid.box[1]={min=[0.005, 0.005], max=[0.105, 0.105]}"});
  expect(o, Expect::guard_stops);
  EXPECT_NE(o.run.message.find("particle "), std::string::npos) << o.run.message;
}

// 9. The block thrown at the right wall at 100 m/s (c = 200 m/s): the wall particles hold it, the
// block piles up against them and the guard stops the run on the density error (25 % at step ~50),
// naming the particle, before any particle leaves the domain.
TEST(Extremes, ThrownOutAtHighSpeed) {
  auto o = run_case("thrown_out", kTank, {"fluid.box[0].velocity=[100.0, 0.0]", "fluid.speed_of_sound=200.0"});
  expect(o, Expect::guard_stops);
  EXPECT_EQ(o.inactive, 0u) << "no particle left the domain";
  EXPECT_NE(o.run.message.find("particle "), std::string::npos) << o.run.message;
}

// 10. The tank 1e4 m from the origin: float64 matches the tank at the origin; in float32 the
// positions are quantised to 1e-3 m (a tenth of the spacing), the model warns, and the density turns
// noisy: the run gains energy and its speeds are off the origin's.
TEST(Extremes, FarFromOriginFloat32AndFloat64) {
  std::vector<std::string> far = {"domain.min=[10000.0, 10000.0]", "domain.max=[10000.2, 10000.2]",
                                  "fluid.box[0].min=[10000.0, 10000.0]", "fluid.box[0].max=[10000.1, 10000.1]"};
  auto at_origin = run_case("origin_fp64", kTank, {"simulation.precision=\"float64\""});
  expect(at_origin, Expect::stable);
  auto f64 = far;
  f64.push_back("simulation.precision=\"float64\"");
  auto o64 = run_case("far_fp64", kTank, f64);
  expect(o64, Expect::stable);
  EXPECT_NEAR(o64.last_max_speed, at_origin.last_max_speed, 0.05 * at_origin.last_max_speed + 1e-3);
  EXPECT_TRUE(at_origin.run.warnings.empty());
  EXPECT_TRUE(o64.run.warnings.empty());
  // float32 at 10 km resolves 0.98 mm = 0.1 spacings: the run warns, and its result is not the
  // origin's (the guard stops it, or its speeds are off by more than half)
  // (measured: it runs to the end with max |v| 2.8 m/s against 0.88 at the origin and gains 139 % of M g H
  // in energy: the quantised positions pump energy in, the physics is lost)
  auto o32 = run_case("far_fp32", kTank, far);
  ASSERT_EQ(o32.run.warnings.size(), 1u);
  EXPECT_NE(o32.run.warnings[0].find("float64"), std::string::npos) << o32.run.warnings[0];
  EXPECT_EQ(o32.run.exit_code, 0) << o32.run.message;
  EXPECT_GT(o32.energy_gain, 0.1) << "float32 at 10 km does not conserve energy";
  EXPECT_GT(std::abs(o32.last_max_speed - at_origin.last_max_speed), 0.5 * at_origin.last_max_speed);
}

// 11. A fluid layer one particle high on the floor: stable.
TEST(Extremes, OneParticleThinLayer) {
  auto o = run_case("thin_layer", kTank, {"fluid.box[0].max=[0.2, 0.01]", "fluid.speed_of_sound=14.0"});
  EXPECT_EQ(o.run.fluid_particles, 20u);
  expect(o, Expect::stable);
}

// 12. PCISPH with eta = 1e-5: every step ends at the iteration cap (pcisph.max_iterations) above eta.
// With pcisph.max_failed_steps = 5 the guard stops the run after 5 such steps, naming the pass.
TEST(Extremes, PcisphEtaBelowReach) {
  auto o = run_case("pcisph_eta_1e-5", kTank,
                    {"simulation.solver=\"pcisph\"", "pcisph.max_density_error=1e-5", "pcisph.max_iterations=10",
                     "pcisph.max_failed_steps=5"});
  expect(o, Expect::guard_stops, 0.05, "pcisph_correct_pressure");
  EXPECT_LE(o.run.steps, 6u);
}

// 13. More particles than the device holds (a 3D box of 1e9 at 1 mm; the grid itself is fine):
// refused before anything is allocated or written, exit 2, with the largest count that would fit.
TEST(Extremes, LargestNRefusedCleanly) {
  RunOptions opt;
  opt.scene = io::load_scene_text(kTank, "huge.toml",
                                  {"simulation.dimension=3", "simulation.gravity=[0.0, -9.81, 0.0]",
                                   "fluid.spacing=1e-3", "fluid.box[0].min=[0.0, 0.0, 0.0]",
                                   "fluid.box[0].max=[1.0, 1.0, 1.0]", "domain.min=[0.0, 0.0, 0.0]",
                                   "domain.max=[1.0, 1.0, 1.0]"});
  opt.out_dir = temp_dir("extremes_largest_n") + "/run";
  RunResult r = run_simulation(opt);
  std::printf("[largest_n] exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.message;
  EXPECT_NE(r.message.find("fit"), std::string::npos) << r.message;
  EXPECT_FALSE(std::filesystem::exists(opt.out_dir)) << "nothing written";
}

// 14. 3D versions (10 x 10 x 10 particles at 0.02 m in a 0.2 m box): fixed dt ten times the CFL
// limit gains energy, the half-spacing overlap stops at the guard; cfl = 1 is stable; two particles
// head-on do not pass (case 6).
const char* kBox3d = R"(
[simulation]
dimension = 3
end_time = 0.05

[fluid]
spacing = 0.02

[[fluid.box]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]

[domain]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.2]

[output]
every = 0.01
)";

TEST(Extremes, ThreeDimensional) {
  // the fixed step ten times the limit: not conservative (measured: the 9 steps to t = 0.05 s complete, the
  // density error stays below the guard's 20 %, and the energy rises by 35 % of M g H)
  auto fixed = run_case("3d_fixed_dt_10x_cfl", kBox3d, {"time_step.mode=\"fixed\"", "time_step.dt=5.8e-3"});
  EXPECT_GT(fixed.energy_gain, 0.1) << "a step ten times the CFL limit gains energy";
  auto cfl = run_case("3d_cfl_1", kBox3d, {"time_step.cfl=0.99999"});
  expect(cfl, Expect::stable);
  auto overlap = run_case("3d_overlap_half_spacing", kBox3d,
                          {"fluid.box[1]={min=[0.01, 0.01, 0.01], max=[0.11, 0.11, 0.11]}"});
  expect(overlap, Expect::guard_stops);
  auto pair = run_case("3d_two_head_on", kBox3d,
                       {"simulation.gravity=[0.0, 0.0, 0.0]", "fluid.speed_of_sound=20.0", "simulation.end_time=0.08",
                        "fluid.artificial_pressure=0.2",
                        "fluid.box[0]={min=[0.04, 0.1, 0.1], max=[0.06, 0.12, 0.12], velocity=[1.0, 0.0, 0.0]}",
                        "fluid.box[1]={min=[0.14, 0.1, 0.1], max=[0.16, 0.12, 0.12], velocity=[-1.0, 0.0, 0.0]}"});
  EXPECT_EQ(pair.run.fluid_particles, 2u);
  expect(pair, Expect::stable, 0.08);
  expect_bounce(pair, "3d_two_head_on");  // as case 6
}

// 14, continued: 3D versions of 3, 4, 5, 7, 9 and 11 in the same 3D box (c derived: 14 m/s).
TEST(Extremes, ThreeDimensionalSoundViscosityFewParticles) {
  // the 0.1 m column at c = 1.4 m/s: the EOS compresses the floor's fluid by 24 % at rest, beyond the
  // 20 % guard, so the guard stops the run in compute_density (measured: step 9, 0.2005)
  auto slow = run_case("3d_sound_x0.1", kBox3d, {"fluid.speed_of_sound=1.4"});
  expect(slow, Expect::guard_stops);
  auto fast = run_case("3d_sound_x10", kBox3d, {"fluid.speed_of_sound=140.0"});
  expect(fast, Expect::stable);
  auto inviscid = run_case("3d_viscosity_0", kBox3d, {"fluid.viscosity=0.0"});
  expect(inviscid, Expect::stable);
  auto thick = run_case("3d_viscosity_1", kBox3d, {"fluid.viscosity=1.0", "fluid.viscosity_model=\"laminar\""});
  expect(thick, Expect::stable);
  EXPECT_LT(thick.last_max_speed, 0.05);
  auto one = run_case("3d_one_particle", kBox3d,
                      {"fluid.box[0].min=[0.08, 0.08, 0.08]", "fluid.box[0].max=[0.1, 0.1, 0.1]",
                       "fluid.speed_of_sound=14.0"});
  EXPECT_EQ(one.run.fluid_particles, 1u);
  expect(one, Expect::stable);
  auto layer = run_case("3d_thin_layer", kBox3d,
                        {"fluid.box[0].max=[0.2, 0.02, 0.2]", "fluid.speed_of_sound=14.0"});
  EXPECT_EQ(layer.run.fluid_particles, 100u);
  expect(layer, Expect::stable);
}

TEST(Extremes, ThreeDimensionalOneCellAndThrown) {
  // support 6 spacings = 0.12 m: the 0.1 m block lies inside one grid cell
  auto cell = run_case("3d_one_cell", kBox3d, {"fluid.support=6.0", "domain.max=[0.24, 0.24, 0.24]"});
  expect(cell, Expect::stable);
  auto thrown = run_case("3d_thrown_out", kBox3d,
                         {"fluid.box[0].velocity=[100.0, 0.0, 0.0]", "fluid.speed_of_sound=200.0"});
  expect(thrown, Expect::guard_stops);
  EXPECT_EQ(thrown.inactive, 0u) << "no particle left the domain";
  EXPECT_NE(thrown.run.message.find("particle "), std::string::npos) << thrown.run.message;
}
