// The step's neighbour lists (simulation.neighbour_lists, issue #20 item 2): the lists against a
// double-precision brute force with wall particles (fluid and boundary neighbours, the slots and
// the counts), and runs with the lists on giving the grid's bits (the same j in the same order) in
// every solver, 2D and 3D, walls, a periodic axis, float64, and particles whose neighbours overflow
// their slots (those loops fall back to the grid). The plan lists the pass and its buffers only
// where the lists are on. (The lists without walls: tests/test_grid.cpp check_neighbours.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "engine/model.h"
#include "engine/simulation.h"
#include "engine/solver.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

// A column of fluid in a tank with wall particles, falling and jittered so neighbourhoods vary.
Scene tank(int dim, const char* solver, Precision prec, bool periodic_x) {
  Scene s;
  s.source = "neighbour lists";
  s.simulation.dimension = dim;
  s.simulation.solver = solver_id(solver);
  s.simulation.precision = prec;
  s.simulation.gravity = {0.0, -9.81, 0.0};
  s.fluid.spacing = dim == 3 ? 0.04 : 0.02;
  s.fluid.support = 2.0;
  s.fluid.viscosity = 1e-4;
  s.fluid.jitter = 0.2;
  s.domain.min = {-0.3, -0.2, dim == 3 ? -0.1 : 0.0};
  s.domain.max = {0.1, 0.2, dim == 3 ? 0.1 : 0.0};
  s.domain.periodic = {periodic_x, false, false};
  s.domain.boundary = BoundaryMode::particles;
  FluidBox b;
  b.min = s.domain.min;
  b.max = {periodic_x ? 0.1 : -0.14, 0.1, dim == 3 ? 0.1 : 0.0};
  b.velocity = {0.3, 0.0, 0.0};
  s.fluid.boxes.push_back(b);
  s.simulation.end_time = 1;
  s.output.every = 1;
  return s;
}

double dist(const Vec3& a, const Vec3& b, const Model& m) {
  double r2 = 0;
  for (int c = 0; c < m.dimension; ++c) {
    double d = a[c] - b[c];
    if (m.scene.domain.periodic[c]) {
      double len = m.scene.domain.max[c] - m.scene.domain.min[c];
      d -= len * std::round(d / len);
    }
    r2 += d * d;
  }
  return std::sqrt(r2);
}

// The state's positions by stable id (frame points are in stable-id order).
std::vector<Vec3> points_of(const io::Frame& f) {
  std::vector<Vec3> x(f.count());
  for (size_t i = 0; i < f.count(); ++i) x[i] = {f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]};
  return x;
}

}  // namespace

// Fluid and boundary neighbours of every fluid particle after steps that moved the fluid: the sets
// within the support (brute force over all fluid and wall particles, double precision; pairs within
// 1e-5 H of the support left out), each once, self included, the counts, the slots filled.
TEST_F(GpuTest, StepListsHoldEveryFluidAndWallNeighbourOnce) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE("dim " + std::to_string(dim));
    Scene s = tank(dim, "dfsph", Precision::float32, false);
    Model m = make_model(s);
    ASSERT_TRUE(m.neighbour_lists) << "auto: on";
    Simulation sim(ctx(), m);
    sim.initialize();
    for (int k = 0; k < 5; ++k) sim.step(sim.next_dt().dt);
    auto lists = sim.step_neighbour_lists();
    auto x = points_of(sim.frame(0));
    auto walls = sim.boundary_frame(0);  // make_boundary order
    ASSERT_EQ(lists.size(), x.size());
    ASSERT_GT(walls.count(), 0u);
    auto wx = points_of(walls);
    const double H = m.support;
    size_t wall_pairs = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const auto& l = lists[i];
      ASSERT_LE(l.fluid_count + l.boundary_count, m.neighbour_capacity) << "no overflow in a tank, particle " << i;
      std::multiset<uint32_t> got_f(l.fluid.begin(), l.fluid.end()), got_b(l.boundary.begin(), l.boundary.end());
      ASSERT_EQ(l.fluid.size(), l.fluid_count);
      ASSERT_EQ(l.boundary.size(), l.boundary_count);
      ASSERT_EQ(got_f.count(uint32_t(i)), 1u) << "self, once";
      for (size_t j = 0; j < x.size(); ++j) {
        double r = dist(x[i], x[j], m);
        if (std::abs(r - H) < 1e-5 * H) continue;
        ASSERT_EQ(got_f.count(uint32_t(j)), r < H ? 1u : 0u) << "fluid " << j << " of " << i << " at r/H " << r / H;
      }
      for (size_t b = 0; b < wx.size(); ++b) {
        double r = dist(x[i], wx[b], m);
        if (std::abs(r - H) < 1e-5 * H) continue;
        ASSERT_EQ(got_b.count(uint32_t(b)), r < H ? 1u : 0u) << "wall " << b << " of " << i << " at r/H " << r / H;
        wall_pairs += r < H;
      }
    }
    EXPECT_GT(wall_pairs, 0u);
  }
}

namespace {

// Raw device state after `steps` steps (positions, velocities, density, pressure): bytes.
std::vector<uint8_t> run_bytes(gpu::Context& ctx, Scene s, NeighbourLists lists, int steps, uint32_t* overflowed) {
  s.simulation.neighbour_lists = lists;
  Model m = make_model(s);
  Simulation sim(ctx, m);
  sim.initialize();
  for (int k = 0; k < steps; ++k) sim.step(sim.next_dt().dt);
  std::vector<uint8_t> out = sim.raw_state("position");
  for (const char* what : {"velocity"}) {
    auto v = sim.raw_state(what);
    out.insert(out.end(), v.begin(), v.end());
  }
  for (const char* field : {"density", "pressure"}) {
    auto v = sim.fields()[field].read<uint8_t>(sim.fields().bytes(field));
    out.insert(out.end(), v.begin(), v.end());
  }
  if (overflowed && m.neighbour_lists) {
    *overflowed = 0;
    for (const auto& l : sim.step_neighbour_lists()) *overflowed += l.fluid_count + l.boundary_count > m.neighbour_capacity;
  }
  return out;
}

}  // namespace

// The lists change which memory a loop reads, not what it sums: every solver's run with them gives
// the grid's bits, in 2D and 3D, with walls, with a periodic axis and in float64.
TEST_F(GpuTest, RunsWithTheListsGiveTheGridsBits) {
  struct Case {
    int dim;
    const char* solver;
    Precision prec;
    bool periodic;
  };
  const Case cases[] = {{2, "dfsph", Precision::float32, false}, {3, "dfsph", Precision::float32, false},
                        {2, "dfsph", Precision::float32, true},  {2, "dfsph", Precision::float64, false},
                        {2, "pcisph", Precision::float32, false}, {3, "pcisph", Precision::float32, false},
                        {2, "wcsph", Precision::float32, false}};
  for (const Case& c : cases) {
    if (c.prec == Precision::float64 && !ctx().info().float64) continue;
    SCOPED_TRACE(std::string(c.solver) + " dim " + std::to_string(c.dim) + (c.periodic ? " periodic x" : "") +
                 (c.prec == Precision::float64 ? " float64" : ""));
    Scene s = tank(c.dim, c.solver, c.prec, c.periodic);
    auto grid = run_bytes(ctx(), s, NeighbourLists::off, 8, nullptr);
    auto listed = run_bytes(ctx(), s, NeighbourLists::on, 8, nullptr);
    ASSERT_EQ(grid.size(), listed.size());
    EXPECT_TRUE(grid == listed) << "the lists changed the sums";
  }
}

// Three blocks overlapping by half a spacing: about 2.5 times the lattice's neighbours, more than
// the slots, so those particles' loops walk the grid; the bits are still the grid's.
TEST_F(GpuTest, ParticlesWhoseNeighboursOverflowTheirSlotsReadTheGrid) {
  for (const char* solver : {"wcsph", "dfsph"}) {
    SCOPED_TRACE(solver);
    Scene s = tank(2, solver, Precision::float32, false);
    s.fluid.jitter = 0;
    FluidBox second = s.fluid.boxes[0];
    second.min = {-0.29, -0.19, 0.0};  // half a spacing off the first box's lattice, diagonally
    second.max = {-0.15, 0.09, 0.0};
    s.fluid.boxes.push_back(second);
    second.min = {-0.29, -0.2, 0.0};  // and a third, half a spacing off along x: ~33 neighbours, 24 slots
    s.fluid.boxes.push_back(second);
    uint32_t overflowed = 0;
    auto grid = run_bytes(ctx(), s, NeighbourLists::off, 2, nullptr);
    auto listed = run_bytes(ctx(), s, NeighbourLists::on, 2, &overflowed);
    EXPECT_GT(overflowed, 0u);
    std::printf("%s: %u particles with more neighbours than their slots\n", solver, overflowed);
    ASSERT_EQ(grid.size(), listed.size());
    EXPECT_TRUE(grid == listed) << "the fallback changed the sums";
  }
}

// The pass and its two buffers exist only where the lists are on (auto and on), and
// DFSPH's wall lists with them; otherwise no list memory at all (the bindings the loops declare
// hold an existing array, never read there).
TEST(NeighbourListsPlan, PassAndBuffersOnlyWhereTheListsAreOn) {
  auto recorded = [](const Plan& p, const char* pass = "build_neighbour_lists") {
    std::string all = " ";
    for (const auto& x : p.step_passes) all += x + " ";
    for (const auto& x : p.setup_passes) all += x + " ";
    return all.find(std::string(" ") + pass) != std::string::npos;
  };
  auto bytes_of = [](const Plan& p, const std::string& name) -> int64_t {
    for (const auto& b : p.buffers)
      if (b.name == name) return int64_t(b.bytes);
    return -1;
  };
  for (const char* solver : {"wcsph", "pcisph", "dfsph"})
    for (NeighbourLists lists : {NeighbourLists::automatic, NeighbourLists::on, NeighbourLists::off}) {
      Scene s = tank(3, solver, Precision::float32, false);
      s.simulation.neighbour_lists = lists;
      Model m = make_model(s);
      const bool on = lists != NeighbourLists::off;
      SCOPED_TRACE(std::string(solver) + " lists " + std::to_string(int(lists)));
      EXPECT_EQ(m.neighbour_lists, on);
      Plan p = make_plan(m, 1000, 400, 64);
      EXPECT_EQ(recorded(p), on);
      // DFSPH's walls with their own constraint list their fluid neighbours too
      EXPECT_EQ(recorded(p, "build_wall_neighbour_lists"), on && std::string(solver) == "dfsph");
      EXPECT_EQ(bytes_of(p, "dfsph_wall_neighbours") >= 0, on && std::string(solver) == "dfsph");
      if (on) {
        EXPECT_EQ(m.neighbour_capacity, 56u) << "1.5 x the 33 lattice points inside a support of 2 spacings, to 8";
        EXPECT_GE(bytes_of(p, "step_neighbours"), int64_t(4) * 56 * 1000);
        EXPECT_GE(bytes_of(p, "step_neighbour_count"), int64_t(8) * 1000);
      } else {
        EXPECT_EQ(bytes_of(p, "step_neighbours"), -1);
        EXPECT_EQ(bytes_of(p, "step_neighbour_count"), -1);
        EXPECT_EQ(bytes_of(p, "dfsph_wall_neighbours"), -1);
      }
    }
  // a support this wide (an extremes case) leaves auto on the grid; "on" says what it would cost
  Scene wide = tank(3, "dfsph", Precision::float32, false);
  wide.fluid.support = 6.0;
  EXPECT_FALSE(make_model(wide).neighbour_lists);
  wide.simulation.neighbour_lists = NeighbourLists::on;
  wide.fluid.support = 12.0;
  EXPECT_THROW(make_model(wide), ModelError);
}

// Test scenes with every feature (surface tension, a sphere, an obstacle, probes, float64, a
// support of 2.5; shifting, which re-lists after it moves the particles; continuity density),
// under each solver: the frames after 10 steps are the grid's, array by array.
TEST_F(GpuTest, FeatureScenesGiveTheGridsFramesWithTheLists) {
  struct Case {
    const char* path;
    std::vector<std::string> sets;
  };
  const Case cases[] = {
      {"tests/scenes/everything_2d.toml", {}},
      {"tests/scenes/everything_2d.toml", {"simulation.solver=\"wcsph\"", "fluid.shifting=\"fickian\""}},
      {"tests/scenes/everything_2d.toml", {"simulation.solver=\"dfsph\""}},
      {"tests/scenes/everything_2d.toml", {"simulation.solver=\"wcsph\"", "fluid.density=\"continuity\"",
                                            "fluid.density_diffusion=\"fourtakas\""}},
      {"tests/scenes/tiny_3d.toml", {}},
  };
  for (const Case& c : cases) {
    std::string what = c.path;
    for (const auto& x : c.sets) what += " " + x;
    SCOPED_TRACE(what);
    std::vector<io::Frame> frames;
    for (const char* lists : {"off", "on"}) {
      auto sets = c.sets;
      sets.push_back(std::string("simulation.neighbour_lists=\"") + lists + "\"");
      Scene s = io::load_scene_file(test::source_path(c.path), sets);
      Model m = make_model(s);
      if (m.scene.simulation.precision == Precision::float64 && !ctx().info().float64) return;
      Simulation sim(ctx(), m);
      sim.initialize();
      for (int k = 0; k < 10; ++k) sim.step(sim.next_dt().dt);
      frames.push_back(sim.frame(0));
    }
    ASSERT_GT(frames[0].count(), 50u);
    ASSERT_EQ(frames[1].points, frames[0].points);
    ASSERT_EQ(frames[1].arrays.size(), frames[0].arrays.size());
    for (size_t a = 0; a < frames[0].arrays.size(); ++a) {
      EXPECT_EQ(frames[1].arrays[a].real, frames[0].arrays[a].real) << frames[0].arrays[a].name;
      EXPECT_EQ(frames[1].arrays[a].integer, frames[0].arrays[a].integer) << frames[0].arrays[a].name;
    }
  }
}
