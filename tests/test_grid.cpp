// engine/grid: the sorted neighbour grid against CPU oracles (std::sort, O(N^2) brute force).
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "engine/grid.h"
#include "engine/simulation.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"
#include "tests/support/sort_check.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

enum class Keys { random, equal, sorted, reversed, few };

std::vector<std::pair<uint32_t, uint32_t>> make_pairs(uint32_t n, Keys kind) {
  std::mt19937 rng(n * 7 + int(kind));
  std::vector<std::pair<uint32_t, uint32_t>> v(n);
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t k = 0;
    switch (kind) {
      case Keys::random: k = rng() % 1000003u; break;
      case Keys::equal: k = 42; break;
      case Keys::sorted: k = i / 3; break;
      case Keys::reversed: k = n - i; break;
      case Keys::few: k = rng() % 5u; break;
    }
    v[i] = {k, i};
  }
  return v;
}

}  // namespace

class Sort : public GpuTest, public ::testing::WithParamInterface<std::tuple<uint32_t, Keys>> {};

static const char* sort_name(GridSort m) {
  return m == GridSort::bitonic ? "bitonic" : m == GridSort::counting ? "counting" : "radix";
}

// Keys::equal at 2^20 puts a million pairs in one cell, Keys::few ~200 000 in each of five.
TEST_P(Sort, EverySortMatchesStdSortAndIsAPermutation) {
  auto [n, kind] = GetParam();
  auto pairs = make_pairs(n, kind);
  for (GridSort method : {GridSort::bitonic, GridSort::counting, GridSort::radix}) {
  SCOPED_TRACE(sort_name(method));
  // The counting sort ranks each cell in one invocation's loop over the cell: bins of
  // thousands of keys are beyond it (lavapipe caps a shader loop at 65535 iterations).
  if (method == GridSort::counting && (kind == Keys::equal || kind == Keys::few) && n > 2048) continue;
  uint32_t cells = std::max<uint32_t>(1000004, n + 2);
  NeighbourGrid grid(ctx(), n, cells, method, "t_");
  std::vector<uint32_t> keys(n);
  for (uint32_t i = 0; i < n; ++i) keys[i] = pairs[i].first;
  ASSERT_NO_FATAL_FAILURE(test::check_grid_sort_matches_std_sort(ctx(), grid, keys));
  }
}

// Keys outside the grid (KEY_OUTSIDE) mixed with cell keys, cells of every occupancy from 0 to
// 70 000 (past 65 535), against std::sort, for the sorts without a cell-size limit.
TEST_F(GpuTest, RadixAndBitonicSortCellsOfAnyOccupancyWithOutsideKeys) {
  const uint32_t n = 70000 + 3 * 4097 + 999;
  std::mt19937 rng(17);
  std::vector<std::pair<uint32_t, uint32_t>> pairs(n);
  const uint32_t cells = 300000;  // 19 bits: three radix digits
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t r = rng() % n, k;
    if (r < 70000) k = 123457;                   // one crowded cell
    else if (r < 70000 + 3 * 4097) k = r % 3;    // three cells of ~4 000
    else if (r % 5 == 0) k = gpu::KEY_OUTSIDE;   // outside the grid
    else k = rng() % cells;                      // scattered
    pairs[i] = {k, i};
  }
  for (GridSort method : {GridSort::bitonic, GridSort::radix}) {
    SCOPED_TRACE(sort_name(method));
    NeighbourGrid grid(ctx(), n, cells, method, "t_");
    std::vector<uint32_t> keys(n);
    for (uint32_t i = 0; i < n; ++i) keys[i] = pairs[i].first;
    ASSERT_NO_FATAL_FAILURE(test::check_grid_sort_matches_std_sort(ctx(), grid, keys));
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, Sort,
                         ::testing::Combine(::testing::Values(0u, 1u, 2u, 7u, 255u, 257u, 1024u, 1025u, 100003u,
                                                              1u << 20),
                                            ::testing::Values(Keys::random, Keys::equal, Keys::sorted, Keys::reversed,
                                                              Keys::few)));

namespace {

Scene grid_scene(int dim, Vec3 lo, Vec3 hi, std::array<bool, 3> periodic, Precision prec) {
  Scene s;
  s.source = "grid-test";
  s.simulation.dimension = dim;
  s.simulation.precision = prec;
  s.simulation.gravity = {0, 0, 0};
  s.fluid.spacing = 0.1;
  s.fluid.support = 2.0;
  s.fluid.speed_of_sound = 10.0;
  s.domain.min = lo;
  s.domain.max = hi;
  s.domain.periodic = periodic;
  s.domain.boundary = BoundaryMode::reflect;  // no wall particles: the grid holds only these
  FluidBox b;
  b.min = lo;
  b.max = hi;
  s.fluid.boxes.push_back(b);
  return s;
}

// O(N^2) neighbour sets by stable id (minimum image on periodic axes), pairs within tol of the
// support radius left out (float32 rounding may put them on either side).
std::vector<std::set<uint32_t>> brute_force(const Model& m, const std::vector<Vec3>& x, const std::vector<bool>& in,
                                            std::vector<std::set<uint32_t>>* ambiguous) {
  const size_t n = x.size();
  std::vector<std::set<uint32_t>> out(n);
  ambiguous->assign(n, {});
  const double H = m.support;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      if (i == j || !in[i] || !in[j]) continue;
      double r2 = 0;
      for (int a = 0; a < m.dimension; ++a) {
        double d = x[i][a] - x[j][a];
        if (m.scene.domain.periodic[a]) {
          double len = m.scene.domain.max[a] - m.scene.domain.min[a];
          d -= len * std::round(d / len);
        }
        r2 += d * d;
      }
      double r = std::sqrt(r2);
      if (std::abs(r - H) < 1e-5 * H) (*ambiguous)[i].insert(uint32_t(j));
      else if (r < H) out[i].insert(uint32_t(j));
    }
  return out;
}

// Runs the GPU grid on positions x and compares every neighbour set with the brute force.
void check_neighbours(gpu::Context& ctx, const Scene& scene, const std::vector<Vec3>& x, const std::vector<bool>& in_grid,
                      bool expect_overflow = false) {
  Scene listed = scene;  // the step's neighbour lists (build_neighbour_lists) are checked beside the grid
  listed.simulation.neighbour_lists = NeighbourLists::on;
  Model m = make_model(listed);
  ASSERT_TRUE(m.neighbour_lists);
  ParticleSet ps;
  ps.position = x;
  ps.velocity.assign(x.size(), Vec3{0, 0, 0});
  Simulation sim(ctx, m, false, &ps);
  std::vector<uint32_t> ids(x.size());
  for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
  std::vector<uint8_t> active(x.size(), 1);
  sim.set_state(x, ps.velocity, ids, active);
  auto gpu_lists = sim.neighbour_lists(1024);
  auto step = sim.step_neighbour_lists();
  ASSERT_EQ(step.size(), x.size());
  uint32_t overflowed = 0;
  std::vector<std::set<uint32_t>> ambiguous;
  auto want = brute_force(m, x, in_grid, &ambiguous);
  size_t pairs = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    std::set<uint32_t> got(gpu_lists[i].begin(), gpu_lists[i].end());
    ASSERT_EQ(got.size(), gpu_lists[i].size()) << "duplicates in the list of " << i;
    for (auto j : ambiguous[i]) got.erase(j);
    ASSERT_EQ(got, want[i]) << "neighbours of particle " << i << " at (" << x[i][0] << ", " << x[i][1] << ", "
                            << x[i][2] << ")";
    pairs += want[i].size();
    // the step's list: the grid's traversal with self (list_neighbours' order), its slots, its count
    const auto& l = step[i];
    std::vector<uint32_t> without_self;
    for (uint32_t j : l.fluid)
      if (j != i) without_self.push_back(j);
    EXPECT_EQ(l.boundary_count, 0u);
    if (!in_grid[i]) continue;
    EXPECT_EQ(l.fluid_count, gpu_lists[i].size() + 1) << "particle " << i;
    EXPECT_EQ(l.fluid.size(), std::min<size_t>(l.fluid_count, m.neighbour_capacity)) << "particle " << i;
    const size_t listed_others = without_self.size();
    ASSERT_LE(listed_others, gpu_lists[i].size());
    EXPECT_TRUE(std::equal(without_self.begin(), without_self.end(), gpu_lists[i].begin()))
        << "the list of particle " << i << " is not the grid's order";
    overflowed += l.fluid_count > m.neighbour_capacity;
  }
  if (expect_overflow) EXPECT_GT(overflowed, 0u) << "some particles have more neighbours than slots";
  if (x.size() > 1) EXPECT_GT(pairs, 0u) << "the test should exercise some neighbours";
  uint32_t outside = 0;
  for (auto o : sim.stats().outside) outside += o;
  EXPECT_EQ(outside, uint32_t(std::count(in_grid.begin(), in_grid.end(), false)));
}

std::vector<Vec3> random_cloud(size_t n, int dim, Vec3 lo, Vec3 hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Vec3> v(n);
  for (auto& p : v)
    for (int a = 0; a < dim; ++a) p[a] = lo[a] + (hi[a] - lo[a]) * std::uniform_real_distribution<double>(0, 1)(rng);
  return v;
}

}  // namespace

class Neighbours : public GpuTest, public ::testing::WithParamInterface<std::tuple<int, Precision>> {};

TEST_P(Neighbours, RandomCloudWithNegativeCoordinatesMatchesBruteForce) {
  auto [dim, prec] = GetParam();
  Vec3 lo{-1.3, -0.7, dim == 3 ? -0.45 : 0.0}, hi{-0.1, 0.35, dim == 3 ? 0.2 : 0.0};
  auto x = random_cloud(dim == 3 ? 1999 : 1501, dim, lo, hi, 11);
  check_neighbours(ctx(), grid_scene(dim, lo, hi, {false, false, false}, prec), x, std::vector<bool>(x.size(), true));
}

TEST_P(Neighbours, AllParticlesInOneCell) {
  auto [dim, prec] = GetParam();
  Vec3 lo{0, 0, 0}, hi{1, 1, dim == 3 ? 1.0 : 0.0};
  auto x = random_cloud(333, dim, {0.41, 0.41, dim == 3 ? 0.41 : 0.0}, {0.59, 0.59, dim == 3 ? 0.59 : 0.0}, 3);
  check_neighbours(ctx(), grid_scene(dim, lo, hi, {false, false, false}, prec), x, std::vector<bool>(x.size(), true),
                   true);  // 333 neighbours each: more than the step's list slots (24 in 2D, 56 in 3D)
}

TEST_P(Neighbours, ParticlesOnCellFacesAndDomainCorners) {
  auto [dim, prec] = GetParam();
  Vec3 lo{0, 0, 0}, hi{1, 1, dim == 3 ? 1.0 : 0.0};
  Scene sc = grid_scene(dim, lo, hi, {false, false, false}, prec);
  Model m = make_model(sc);
  std::vector<Vec3> x;
  // cell faces of the grid (multiples of the cell size from the grid origin), inside the domain
  for (int k = 0; k <= (dim == 3 ? 5 : 0); ++k)
    for (int j = 0; j <= 5; ++j)
      for (int i = 0; i <= 5; ++i)
        x.push_back({m.grid_min[0] + i * m.cell_size[0], m.grid_min[1] + j * m.cell_size[1],
                     dim == 3 ? m.grid_min[2] + k * m.cell_size[2] : 0.0});
  // domain corners
  for (int c = 0; c < (dim == 3 ? 8 : 4); ++c) x.push_back({c & 1 ? 1.0 : 0.0, c & 2 ? 1.0 : 0.0, c & 4 ? 1.0 : 0.0});
  std::vector<bool> in(x.size(), true);
  check_neighbours(ctx(), sc, x, in);
}

TEST_P(Neighbours, PeriodicWrapInEachAxis) {
  auto [dim, prec] = GetParam();
  for (int axis = 0; axis < dim; ++axis) {
    std::array<bool, 3> per{false, false, false};
    per[axis] = true;
    Vec3 lo{0, 0, 0}, hi{1.2, 0.8, dim == 3 ? 0.6 : 0.0};
    auto x = random_cloud(dim == 3 ? 1200 : 700, dim, lo, hi, 5 + axis);
    SCOPED_TRACE("periodic axis " + std::to_string(axis));
    check_neighbours(ctx(), grid_scene(dim, lo, hi, per, prec), x, std::vector<bool>(x.size(), true));
  }
}

TEST_P(Neighbours, ParticlesOutsideTheGridAreCountedAndExcluded) {
  auto [dim, prec] = GetParam();
  Vec3 lo{0, 0, 0}, hi{1, 1, dim == 3 ? 1.0 : 0.0};
  auto x = random_cloud(400, dim, lo, hi, 9);
  std::vector<bool> in(x.size(), true);
  // far outside every face (beyond the grid's padding)
  for (int a = 0; a < dim; ++a)
    for (double side : {-3.0, 4.0}) {
      Vec3 p{0.5, 0.5, dim == 3 ? 0.5 : 0.0};
      p[a] = side;
      x.push_back(p);
      in.push_back(false);
    }
  check_neighbours(ctx(), grid_scene(dim, lo, hi, {false, false, false}, prec), x, in);
}

TEST_P(Neighbours, SingleParticleAndNone) {
  auto [dim, prec] = GetParam();
  Vec3 lo{0, 0, 0}, hi{1, 1, dim == 3 ? 1.0 : 0.0};
  check_neighbours(ctx(), grid_scene(dim, lo, hi, {false, false, false}, prec), {{0.5, 0.5, 0}}, {true});
}

INSTANTIATE_TEST_SUITE_P(DimPrecision, Neighbours,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(Precision::float32, Precision::float64)));

TEST_F(GpuTest, CellRangesCoverEverySortedParticleOnce) {
  Vec3 lo{0, 0, 0}, hi{1, 1, 1};
  Scene sc = grid_scene(3, lo, hi, {false, false, false}, Precision::float32);
  Model m = make_model(sc);
  auto x = random_cloud(777, 3, lo, hi, 21);
  ParticleSet ps{x, std::vector<Vec3>(x.size(), Vec3{0, 0, 0})};
  Simulation sim(ctx(), m, false, &ps);
  sim.initialize();
  auto start = sim.fluid_grid().cell_start().read<uint32_t>(m.cell_count);
  auto end = sim.fluid_grid().cell_end().read<uint32_t>(m.cell_count);
  auto pairs = sim.fluid_grid().pairs().read<uint32_t>(2ull * sim.fluid_grid().padded());
  std::vector<int> covered(x.size(), 0);
  uint32_t first_cell = UINT32_MAX, last_cell = 0, empty = 0;
  for (uint32_t c = 0; c < m.cell_count; ++c) {
    if (start[c] == gpu::CELL_EMPTY) {
      ++empty;
      continue;
    }
    first_cell = std::min(first_cell, c);
    last_cell = std::max(last_cell, c);
    ASSERT_LT(start[c], end[c]);
    for (uint32_t i = start[c]; i < end[c]; ++i) {
      ASSERT_EQ(pairs[2ull * i], c);
      covered[i]++;
    }
  }
  for (int c : covered) ASSERT_EQ(c, 1);
  EXPECT_EQ(first_cell, pairs[0]);
  EXPECT_EQ(last_cell, pairs[2ull * (x.size() - 1)]);
  EXPECT_GT(empty, 0u) << "the padding cells outside the domain are empty";
}

// A whole run: every sort gives the same bits after steps that re-sort moving fluid and the walls
// (the pairs are sorted by (key, index) by all of them), in 2D and 3D.
TEST_F(GpuTest, EverySortGivesTheSameBitsOverSteps) {
  for (const char* path : {"tests/scenes/everything_2d.toml", "tests/scenes/tiny_3d.toml"}) {
    SCOPED_TRACE(path);
    std::vector<io::Frame> frames;
    std::vector<std::vector<uint32_t>> sorted;
    for (GridSort method : {GridSort::bitonic, GridSort::radix, GridSort::counting}) {
      Scene sc = io::load_scene_file(test::source_path(path));
      sc.simulation.grid_sort = method;
      sc.fluid.jitter = 0.3;  // cells of uneven occupancy that change from step to step
      Model m = make_model(sc);
      Simulation sim(ctx(), m, false);
      sim.initialize();
      for (int k = 0; k < 12; ++k) sim.step(sim.next_dt().dt);
      frames.push_back(sim.frame(0));
      sorted.push_back(sim.fluid_grid().pairs().read<uint32_t>(2ull * sim.fluid_count()));
      ASSERT_GT(sim.fluid_count(), 100u);
    }
    for (size_t k = 1; k < frames.size(); ++k) {
      SCOPED_TRACE(k == 1 ? "radix" : "counting");
      EXPECT_EQ(sorted[k], sorted[0]) << "the sorted pairs of the last step";
      ASSERT_EQ(frames[k].points, frames[0].points);  // doubles from the same floats: bitwise
      ASSERT_EQ(frames[k].arrays.size(), frames[0].arrays.size());
      for (size_t a = 0; a < frames[0].arrays.size(); ++a) {
        EXPECT_EQ(frames[k].arrays[a].real, frames[0].arrays[a].real) << frames[0].arrays[a].name;
        EXPECT_EQ(frames[k].arrays[a].integer, frames[0].arrays[a].integer) << frames[0].arrays[a].name;
      }
    }
  }
}
