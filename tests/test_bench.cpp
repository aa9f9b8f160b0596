// tools/vksph/cmd_bench and engine/bench: `vksph bench --quick` runs and its JSON has sane fields.
// No timing is asserted (docs/DESIGN.md §6): only that the figures exist, are positive and consistent.
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tools/app/bench.h"
#include "io/scene.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::run_cli;
using vksph::test::source_path;
using vksph::test::temp_dir;

TEST(Bench, QuickJsonHasSaneFields) {
  std::string dir = temp_dir("bench_quick");
  std::string json_path = dir + "/bench.json";
  auto r = run_cli("bench --quick --sort --steps 2 --scene " + source_path("scenes/dam_break_3d.toml") +
                   " --json " + json_path);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("upd/s"), std::string::npos) << "a text table on stdout";
  std::ifstream f(json_path);
  ASSERT_TRUE(f.good());
  nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_FALSE(j["device"]["name"].get<std::string>().empty());
  EXPECT_FALSE(j["device"]["vulkan"].get<std::string>().empty());
  ASSERT_EQ(j["steps"].size(), 1u);
  const auto& s = j["steps"][0];
  ASSERT_EQ(s["status"], "ok");
  EXPECT_EQ(s["solver"], "wcsph");
  uint32_t fluid = s["fluid_particles"];
  EXPECT_GE(fluid, 4096u);
  EXPECT_LT(fluid, 4096u * 13 / 10) << "the spacing is chosen for about the asked count";
  EXPECT_GT(s["boundary_particles"].get<uint32_t>(), 0u);
  EXPECT_EQ(s["steps"], 2);
  double ms = s["ms_per_step"], ups = s["particle_updates_per_s"];
  EXPECT_GT(ms, 0.0);
  EXPECT_NEAR(ups, fluid / (ms * 1e-3), 1e-6 * ups);
  EXPECT_GT(s["simulated_s_per_wall_s"].get<double>(), 0.0);
  EXPECT_GE(s["host_ms_per_step"].get<double>(), 0.0);
  // Every step pass got a timestamp; the grid build is part of the GPU time.
  for (const char* p : {"integrate", "hash_particles", "find_cell_ranges", "reorder_particles", "compute_density",
                        "compute_forces"})
    EXPECT_TRUE(s["pass_ms"].contains(p)) << p;
  double grid = s["grid_build_ms_per_step"], gpu = s["gpu_ms_per_step"];
  EXPECT_GT(grid, 0.0);
  EXPECT_LE(grid, gpu);
  // A cubic spline with support 2 dx on a cubic lattice has about 32 neighbours inside.
  double nb = s["mean_neighbours"];
  EXPECT_GT(nb, 10.0);
  EXPECT_LT(nb, 40.0);
  double bpp = s["device_bytes_per_particle"];
  EXPECT_GT(bpp, 50.0);
  EXPECT_LT(bpp, 400.0);

  // The roofline: the device's own limits, then per neighbour pass counts that obey the loop's
  // geometry (a neighbour is a candidate; at most 3^3 cells per loop) and rates below the limits.
  double copy_bw = j["device_limits"]["copy_bytes_per_s"], fma = j["device_limits"]["fma_flops_per_s"];
  EXPECT_GT(copy_bw, 1e8) << "a storage-buffer copy faster than 0.1 GB/s";
  EXPECT_GT(fma, 1e9) << "more than 1 GFLOP/s";
  std::map<std::string, nlohmann::json> roof;
  for (const auto& q : s["roofline"]) roof[q["pass"].get<std::string>()] = q;
  for (const char* p : {"compute_density", "compute_forces", "compute_wall_pressure"}) {
    ASSERT_TRUE(roof.count(p)) << p << " in the roofline";
    const auto& q = roof[p];
    SCOPED_TRACE(p);
    double cand = q["candidates_per_step"], nb = q["neighbours_per_step"], bytes = q["bytes_per_step"];
    EXPECT_EQ(q["executions_per_step"].get<double>(), 1.0) << "WCSPH runs each pass once a step";
    EXPECT_GT(nb, 0.0);
    EXPECT_LE(nb, cand);
    EXPECT_GE(bytes, 16.0 * cand) << "at least a float32 position per candidate";
    EXPECT_NEAR(q["candidates_per_s"].get<double>() * q["ms_per_step"].get<double>() * 1e-3, cand, 1e-9 * cand);
    EXPECT_LE(q["neighbours_per_s"].get<double>(), q["candidates_per_s"].get<double>());
    double ff = q["flop_fraction"], bf = q["bandwidth_fraction"];
    EXPECT_GT(ff, 0.0);
    EXPECT_LE(ff, 1.0) << "the distance test alone cannot beat the FMA probe";
    EXPECT_GT(bf, 0.0);
    EXPECT_LT(bf, 50.0) << "cached reads may pass the copy bandwidth, not by 50x";
  }
  // The host's counts against the GPU's: its fluid neighbours (itself included) are count_neighbours'
  // (itself excluded) + 1 per particle, up to the pairs at the support's edge, which float32 rounding
  // may put on either side (on a lattice with H = 2 dx, every axis neighbour at 2 dx is one).
  double edge = s["roofline_fluid_edge_pairs"];
  EXPECT_NEAR(s["roofline_fluid_neighbours"].get<double>(), nb + 1.0, edge + 0.01 * nb);
  EXPECT_EQ(roof["compute_density"]["candidates_per_step"], roof["compute_forces"]["candidates_per_step"])
      << "the same loops";
  // 27 cells of side H hold 27 / (4 pi / 3) = 6.4 times the support sphere's volume (fewer at the
  // free surface and walls, where both counts shrink): the grid walk of build_neighbour_lists (on by
  // default); the loops that read its lists visit their neighbours only.
  ASSERT_TRUE(roof.contains("build_neighbour_lists"));
  EXPECT_GT(roof["build_neighbour_lists"]["candidates_per_step"].get<double>(),
            3.0 * roof["build_neighbour_lists"]["neighbours_per_step"].get<double>());
  EXPECT_EQ(roof["compute_density"]["candidates_per_step"], roof["compute_density"]["neighbours_per_step"]);
  EXPECT_EQ(roof["build_neighbour_lists"]["neighbours_per_step"], roof["compute_density"]["neighbours_per_step"]);

  ASSERT_EQ(j["sort"].size(), 1u);
  const auto& q = j["sort"][0];
  EXPECT_EQ(q["pairs"], 65536);
  EXPECT_GT(q["std_sort_ms"].get<double>(), 0.0);
  for (const char* m : {"bitonic", "counting", "radix"}) {
    EXPECT_TRUE(q[m]["equal_to_std_sort"].get<bool>()) << m;
    EXPECT_GT(q[m]["sort_ms"].get<double>(), 0.0) << m;
    EXPECT_GT(q[m]["grid_build_ms"].get<double>(), 0.0) << m;
  }
}

TEST(Bench, BadFlagsExit2AndWriteNothing) {
  std::string dir = temp_dir("bench_bad");
  std::string json_path = dir + "/bench.json";
  for (const std::string& args : {"--steps 0", "--sizes 12q", "--solver sph", "--precision float16",
                                  "--grid-sort quick", "--scene no_such_scene", "--no-such-flag",
                                  "--json /no/such/dir/b.json", "--quick --device no-such-device"}) {
    auto r = run_cli("bench " + args + " --json " + json_path);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(json_path)) << args;
  }
}

// --quick alone runs no sort: its help must not promise one (issue 21, item 17).
TEST(Bench, QuickHelpSaysTheSortNeedsSort) {
  auto r = run_cli("bench --help");
  ASSERT_EQ(r.status, 0) << r.output;
  std::istringstream lines(r.output);
  std::string line, quick;
  while (std::getline(lines, line))
    if (line.find("--quick") != std::string::npos && line.find("small and short") != std::string::npos) quick = line;
  ASSERT_FALSE(quick.empty()) << r.output;
  if (quick.find("sort") != std::string::npos) EXPECT_NE(quick.find("with --sort"), std::string::npos) << quick;
}

TEST(Bench, PcisphRunsOrIsReportedNotAvailable) {
  std::string dir = temp_dir("bench_pcisph");
  std::string json_path = dir + "/bench.json";
  auto r = run_cli("bench --quick --steps 1 --solver pcisph --scene " + source_path("scenes/dam_break_2d.toml") +
                   " --json " + json_path);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream f(json_path);
  nlohmann::json j = nlohmann::json::parse(f);
  std::string status = j["steps"][0]["status"];
  EXPECT_TRUE(status == "ok" || status.starts_with("not available")) << status;
}

TEST(Bench, SpacingForParticlesHitsTheCount) {
  Scene s = io::load_scene_file(source_path("scenes/dam_break_3d.toml"));
  for (uint64_t n : {16384ull, 65536ull, 1048576ull}) {
    double dx = spacing_for_particles(s, n);
    // 0.4 x 0.5 x 0.6 m box: floor(L / dx) lattice points per axis.
    double count = std::floor(0.4 / dx + 1e-6) * std::floor(0.5 / dx + 1e-6) * std::floor(0.6 / dx + 1e-6);
    EXPECT_GE(count, double(n));
    EXPECT_LT(count, 1.15 * n);
  }
}
