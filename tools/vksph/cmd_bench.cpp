// vksph bench [--json FILE] [--scene NAME|PATH] [--sizes LIST] [--solver LIST] [--precision LIST]
//             [--grid-sort LIST] [--steps N] [--warmup N] [--timed-steps N] [--quick] [--sort]
//             [--sort-only] [--sort-sizes LIST] [--set K=V]... [--device N|NAME]
// Throughput and per-pass GPU time of whole steps, and the grid sort against std::sort (docs/DESIGN.md §6).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tools/app/bench.h"
#include "engine/gpu/context.h"
#include "engine/solver.h"
#include "io/scene.h"
#include "tools/vksph/commands.h"

namespace vksph::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BenchArgs {
  std::string json_path, scene = "dam_break_3d", device;
  std::string sizes, solvers, precisions, sorts, sort_sizes;
  std::vector<std::string> sets;
  int steps = -1, warmup = -1, timed_steps = -1, repeats = -1;
  bool quick = false, sort = false, sort_only = false;
};

struct BadFlag : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// "16k" = 16 384, "1M" = 1 048 576, "50000" = 50 000.
uint32_t parse_count(const std::string& flag, const std::string& tok) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(tok, &used);
  } catch (const std::exception&) {
    throw BadFlag(flag + ": '" + tok + "' is not a particle count (e.g. 16k, 1M, 50000)");
  }
  std::string suffix = tok.substr(used);
  if (suffix == "k" || suffix == "K") v *= 1024;
  else if (suffix == "M" || suffix == "m") v *= 1048576;
  else if (!suffix.empty()) throw BadFlag(flag + ": unknown suffix in '" + tok + "' (k = 1024, M = 1048576)");
  if (!(v >= 1) || v > 4e9) throw BadFlag(flag + ": '" + tok + "' is out of range (1 .. 4e9)");
  return uint32_t(v);
}

std::vector<uint32_t> parse_counts(const std::string& flag, const std::string& list) {
  std::vector<uint32_t> out;
  for (const auto& t : split(list)) out.push_back(parse_count(flag, t));
  if (out.empty()) throw BadFlag(flag + ": empty list");
  return out;
}

std::vector<std::string> parse_choice(const std::string& flag, const std::string& list,
                                      const std::vector<std::string>& allowed) {
  auto v = split(list);
  if (v.empty()) throw BadFlag(flag + ": empty list");
  for (const auto& x : v)
    if (std::find(allowed.begin(), allowed.end(), x) == allowed.end()) {
      std::string all;
      for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
      throw BadFlag(flag + ": unknown value '" + x + "' (one of: " + all + ")");
    }
  return v;
}

// The registry's solvers, comma-separated: --solver's default and allowed values.
std::string solver_list() {
  std::string all;
  for (const auto& r : solver_registry()) all += (all.empty() ? "" : ",") + std::string(r.name);
  return all;
}

std::string short_count(uint64_t n) {
  char b[32];
  if (n >= 1048576 && n % 1048576 == 0) std::snprintf(b, sizeof b, "%lluM", (unsigned long long)(n >> 20));
  else if (n >= 1024 && n % 1024 == 0) std::snprintf(b, sizeof b, "%lluk", (unsigned long long)(n >> 10));
  else std::snprintf(b, sizeof b, "%llu", (unsigned long long)n);
  return b;
}

// A scene name (dam_break_3d) is looked up in scenes/ beside the working directory, then beside the
// executable's build directory; anything else is a path.
std::string find_scene(const std::string& s) {
  if (fs::exists(s)) return s;
  if (s.find('/') != std::string::npos || s.ends_with(".toml")) throw BadFlag("--scene: no such file: " + s);
  std::vector<fs::path> roots{fs::current_path()};
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) roots.push_back(p);
  for (const auto& r : roots) {
    fs::path c = r / "scenes" / (s + ".toml");
    if (fs::exists(c)) return c.string();
  }
  throw BadFlag("--scene: no scene named '" + s + "' (looked for scenes/" + s +
                ".toml here and above the vksph binary); give a path");
}

void progress(const std::string& what) {
  std::fprintf(stderr, "bench: %s\n", what.c_str());
  std::fflush(stderr);
}

json pass_json(const std::map<std::string, double>& m) {
  json j = json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

std::string pass_line(const std::map<std::string, double>& m) {
  std::vector<std::pair<double, std::string>> v;
  for (const auto& [k, ms] : m) v.push_back({ms, k});
  std::sort(v.rbegin(), v.rend());
  std::string out;
  char b[96];
  for (const auto& [ms, k] : v) {
    std::snprintf(b, sizeof b, "%s%s %.3g", out.empty() ? "" : ", ", k.c_str(), ms);
    out += b;
  }
  return out;
}

struct Config {
  std::string solver, precision, sort;
  uint32_t target;
};

}  // namespace

Command bench_command() {
  auto a = std::make_shared<BenchArgs>();
  Command c;
  c.add_fn = [a](CLI::App& app) {
    auto* sub = app.add_subcommand("bench", "throughput and per-pass GPU times; grid sort against std::sort");
    sub->add_option("--json", a->json_path, "also write the results as JSON to FILE");
    sub->add_option("--scene", a->scene, "dam_break_3d (default), dam_break_2d or a scene file");
    sub->add_option("--sizes", a->sizes, "fluid particle counts, e.g. 16k,64k,256k,1M (k = 1024)");
    sub->add_option("--solver", a->solvers, "solvers: " + solver_list() + " (default all)");
    sub->add_option("--precision", a->precisions,
                    "float32,float64 (default: float32 at every size and float64 at the smallest)");
    sub->add_option("--grid-sort", a->sorts, "grid sorts: radix,bitonic,counting (default: the scene's)");
    sub->add_option("--steps", a->steps, "measured steps per configuration (default 8, quick 3)");
    sub->add_option("--warmup", a->warmup, "warm-up steps (default 2, quick 1)");
    sub->add_option("--timed-steps", a->timed_steps, "further steps with per-pass GPU timestamps (default 2, quick 1)");
    sub->add_flag("--quick", a->quick,
                  "small and short: 4k particles, wcsph, float32, 3 steps (with --sort or --sort-only: one sort size, 64k)");
    sub->add_flag("--sort", a->sort, "also run the grid-sort benchmark");
    sub->add_flag("--sort-only", a->sort_only, "run only the grid-sort benchmark");
    sub->add_option("--sort-sizes", a->sort_sizes, "pair counts of the sort benchmark (default 64k..4M)");
    sub->add_option("--repeats", a->repeats, "wall-clock repeats per sort and size (default 3, quick 1)");
    sub->add_option("--set", a->sets, "override a scene key: --set fluid.viscosity=0 (repeatable)");
    sub->add_option("--device", a->device, "Vulkan device index or name (see vksph devices; default VKSPH_DEVICE)");
    return sub;
  };
  c.run = [a](const Environment& env) -> int {
    // ---- what to run --------------------------------------------------------------------
    std::vector<Config> configs;
    std::vector<uint32_t> sort_sizes;
    std::string scene_path;
    StepBenchOptions so;
    SortBenchOptions xo;
    try {
      if (a->steps == 0 || a->steps < -1 || a->warmup < -1 || a->timed_steps < -1 || a->repeats == 0 || a->repeats < -1)
        throw BadFlag("--steps and --repeats must be >= 1, --warmup and --timed-steps >= 0");
      so.steps = a->steps >= 0 ? a->steps : a->quick ? 3 : 8;
      so.warmup = a->warmup >= 0 ? a->warmup : a->quick ? 1 : 2;
      so.timed_steps = a->timed_steps >= 0 ? a->timed_steps : a->quick ? 1 : 2;
      xo.repeats = a->repeats > 0 ? a->repeats : a->quick ? 1 : 3;
      if (!a->json_path.empty()) {
        fs::path dir = fs::absolute(a->json_path).parent_path();
        if (!fs::is_directory(dir)) throw BadFlag("--json: no such directory: " + dir.string());
      }
      const bool steps_section = !a->sort_only;
      const bool sort_section = a->sort || a->sort_only;
      if (sort_section)
        sort_sizes = a->sort_sizes.empty() ? (a->quick ? std::vector<uint32_t>{1u << 16}
                                                       : std::vector<uint32_t>{1u << 16, 1u << 17, 1u << 18, 1u << 19,
                                                                               1u << 20, 1u << 21, 1u << 22})
                                           : parse_counts("--sort-sizes", a->sort_sizes);
      if (steps_section) {
        scene_path = find_scene(a->scene);
        auto sizes = a->sizes.empty() ? (a->quick ? std::vector<uint32_t>{4096}
                                                  : std::vector<uint32_t>{16384, 65536, 262144, 1048576})
                                      : parse_counts("--sizes", a->sizes);
        auto solvers = a->solvers.empty() ? (a->quick ? std::vector<std::string>{solver_registry()[0].name}
                                                      : split(solver_list()))
                                          : parse_choice("--solver", a->solvers, split(solver_list()));
        auto precisions = parse_choice("--precision", a->precisions.empty() ? "float32" : a->precisions,
                                       {"float32", "float64"});
        Scene base = io::load_scene_file(scene_path, a->sets);
        std::string default_sort = base.simulation.grid_sort == GridSort::counting  ? "counting"
                                   : base.simulation.grid_sort == GridSort::bitonic ? "bitonic"
                                                                                    : "radix";
        auto sorts = parse_choice("--grid-sort", a->sorts.empty() ? default_sort : a->sorts,
                                  {"radix", "bitonic", "counting"});
        for (const auto& solver : solvers)
          for (const auto& sort : sorts) {
            for (const auto& prec : precisions)
              for (uint32_t n : sizes) configs.push_back({solver, prec, sort, n});
            // The standard set adds float64 at the smallest size.
            if (a->precisions.empty() && !a->quick)
              configs.push_back({solver, "float64", sort, *std::min_element(sizes.begin(), sizes.end())});
          }
      }
    } catch (const BadFlag& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }

    std::unique_ptr<gpu::Context> ctx;
    try {
      gpu::ContextOptions co = context_options(env, a->device);
      ctx = std::make_unique<gpu::Context>(co);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
    const auto& dev = ctx->info();
    const char* lp = std::getenv("LP_NUM_THREADS");
    std::printf("vksph bench %s\n", VKSPH_VERSION);
    std::printf("device   %s (%s), driver %s %s, Vulkan %s\n", dev.name.c_str(), dev.type.c_str(), dev.driver.c_str(),
                dev.driver_info.c_str(), dev.api_version.c_str());
    std::printf("host     %u hardware threads, LP_NUM_THREADS=%s, workgroup size %u\n",
                std::thread::hardware_concurrency(), lp ? lp : "(unset)", ctx->workgroup_size());
    json out;
    out["version"] = VKSPH_VERSION;
    out["device"] = {{"name", dev.name},           {"type", dev.type},
                     {"driver", dev.driver},       {"driver_info", dev.driver_info},
                     {"vulkan", dev.api_version},  {"float64", dev.float64},
                     {"workgroup_size", ctx->workgroup_size()}};
    out["host"] = {{"hardware_threads", std::thread::hardware_concurrency()}, {"lp_num_threads", lp ? lp : ""}};
    out["options"] = {{"scene", a->scene}, {"steps", so.steps}, {"warmup", so.warmup},
                      {"timed_steps", so.timed_steps}, {"quick", a->quick}, {"sets", a->sets}};
    bool any_failed = false;

    // ---- whole steps --------------------------------------------------------------------
    DeviceLimits limits;
    if (!configs.empty()) {
      progress("device limits: copy bandwidth and FMA rate probes");
      try {
        limits = measure_device_limits(*ctx);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: device limit probes failed: %s\n", e.what());
        any_failed = true;
      }
      std::printf("limits   %.3g GB/s storage-buffer copy (read + written, %.0f MB), %.3g GFLOP/s fp32 FMA\n",
                  limits.copy_bytes_per_s * 1e-9, limits.copy_bytes * 1e-6, limits.fma_flops_per_s * 1e-9);
      out["device_limits"] = {{"copy_bytes_per_s", limits.copy_bytes_per_s},
                              {"fma_flops_per_s", limits.fma_flops_per_s},
                              {"copy_bytes", limits.copy_bytes},
                              {"fma_flops", limits.fma_flops}};
      std::printf("scene    %s; %d warm-up, %d measured (median), %d timed steps per configuration\n\n",
                  scene_path.c_str(), so.warmup, so.steps, so.timed_steps);
      std::printf("%-7s %-7s %-8s %9s %9s %9s %9s %8s %8s %8s %7s %7s %9s  %s\n", "solver", "prec", "sort", "fluid",
                  "boundary", "ms/step", "upd/s", "host_ms", "grid_ms", "gpu_ms", "neigh", "B/ptcl", "sim_s/s",
                  "status");
      json rows = json::array();
      std::vector<std::pair<std::string, StepBenchResult>> done;
      for (size_t i = 0; i < configs.size(); ++i) {
        const Config& cf = configs[i];
        std::string tag = "[" + std::to_string(i + 1) + "/" + std::to_string(configs.size()) + "] " + cf.solver +
                          " " + cf.precision + " " + cf.sort + " " + short_count(cf.target);
        StepBenchResult r;
        try {
          std::vector<std::string> sets = a->sets;
          sets.push_back("simulation.solver=\"" + cf.solver + "\"");
          sets.push_back("simulation.precision=\"" + cf.precision + "\"");
          sets.push_back("simulation.grid_sort=\"" + cf.sort + "\"");
          Scene s = io::load_scene_file(scene_path, sets);
          char sp[64];
          std::snprintf(sp, sizeof sp, "fluid.spacing=%.17g", spacing_for_particles(s, cf.target));
          sets.push_back(sp);
          s = io::load_scene_file(scene_path, sets);
          so.progress = [&](const std::string& m) { progress(tag + ": " + m); };
          r = bench_steps(*ctx, s, so, limits.copy_bytes_per_s > 0 ? &limits : nullptr);
        } catch (const std::exception& e) {
          r.status = std::string("failed: ") + e.what();
        }
        any_failed |= r.status.starts_with("failed");
        if (r.status == "ok")
          std::printf("%-7s %-7s %-8s %9u %9u %9.2f %9.3g %8.2f %8.2f %8.2f %7.1f %7.1f %9.3g  ok\n", cf.solver.c_str(),
                      cf.precision.c_str(), cf.sort.c_str(), r.fluid, r.boundary, r.ms_per_step_median, r.updates_per_s,
                      r.host_ms_per_step, r.grid_ms_per_step, r.gpu_ms_per_step, r.mean_neighbours,
                      r.bytes_per_particle, r.sim_s_per_wall_s);
        else
          std::printf("%-7s %-7s %-8s %9s %9s %9s %9s %8s %8s %8s %7s %7s %9s  %s\n", cf.solver.c_str(),
                      cf.precision.c_str(), cf.sort.c_str(), short_count(cf.target).c_str(), "-", "-", "-", "-", "-",
                      "-", "-", "-", "-", r.status.c_str());
        std::fflush(stdout);
        json j = {{"solver", cf.solver}, {"precision", cf.precision}, {"grid_sort", cf.sort},
                  {"target_particles", cf.target}, {"status", r.status}};
        if (r.status == "ok") {
          j.update({{"fluid_particles", r.fluid}, {"boundary_particles", r.boundary}, {"spacing", r.spacing},
                    {"steps", r.steps}, {"timed_steps", r.timed_steps}, {"setup_s", r.setup_s},
                    {"ms_per_step", r.ms_per_step_median}, {"ms_per_step_mean", r.ms_per_step_mean},
                    {"ms_per_step_min", r.ms_per_step_min}, {"particle_updates_per_s", r.updates_per_s},
                    {"host_ms_per_step", r.host_ms_per_step}, {"grid_build_ms_per_step", r.grid_ms_per_step},
                    {"gpu_ms_per_step", r.gpu_ms_per_step}, {"timed_ms_per_step", r.timed_ms_per_step},
                    {"pass_ms", pass_json(r.pass_ms)}, {"mean_neighbours", r.mean_neighbours},
                    {"device_bytes_per_particle", r.bytes_per_particle}, {"device_bytes", r.device_bytes},
                    {"simulated_s_per_wall_s", r.sim_s_per_wall_s}, {"mean_dt", r.mean_dt},
                    {"mean_iterations", r.mean_iterations},
                    {"step_passes", r.step_passes}});
          json roof = json::array();
          for (const auto& q : r.roofline)
            roof.push_back({{"pass", q.pass}, {"executions_per_step", q.executions},
                            {"candidates_per_step", q.candidates}, {"neighbours_per_step", q.neighbours},
                            {"bytes_per_step", q.bytes}, {"ms_per_step", q.ms},
                            {"candidates_per_s", q.candidates_per_s}, {"neighbours_per_s", q.neighbours_per_s},
                            {"bytes_per_s", q.bytes_per_s}, {"bandwidth_fraction", q.bandwidth_fraction},
                            {"flop_fraction", q.flop_fraction}});
          j["roofline"] = roof;
          j["roofline_fluid_neighbours"] = r.roofline_fluid_neighbours;
          j["roofline_fluid_edge_pairs"] = r.roofline_fluid_edge_pairs;
          done.push_back({tag, r});
        }
        rows.push_back(j);
      }
      out["steps"] = rows;
      if (!done.empty()) {
        std::printf("\nGPU ms per step by pass (timestamps; fills, copies and barriers not included):\n");
        for (const auto& [tag, r] : done) {
          char its[64] = "";
          if (r.mean_iterations > 0) std::snprintf(its, sizeof its, " (%.1f iterations per step)", r.mean_iterations);
          std::printf("  %s%s: %s\n", tag.c_str(), its, pass_line(r.pass_ms).c_str());
        }
        std::printf("\nRoofline of the neighbour passes (per step; candidates = particles of the 3^d cells each loop "
                    "visits,\nor the entries of the step's neighbour lists for a loop that reads them (cand/nb 1); "
                    "neighbours = inside\nthe support; bytes = what the loop reads: candidate positions, cell ranges "
                    "or list entries,\nneighbour fields (build_neighbour_lists: and the slots it writes); %% of the "
                    "copy bandwidth and of\nthe FMA rate, the latter for the distance test only):\n");
        for (const auto& [tag, r] : done) {
          if (r.roofline.empty()) continue;
          std::printf("  %s\n  %-24s %7s %10s %10s %9s %9s %9s %8s %8s\n", tag.c_str(), "pass", "loops", "cand/s",
                      "neigh/s", "GB/s", "ms", "cand/nb", "%copy", "%fma");
          for (const auto& q : r.roofline)
            std::printf("  %-24s %7.2f %10.3g %10.3g %9.3g %9.3g %9.2f %8.2f %8.3f\n", q.pass.c_str(), q.executions,
                        q.candidates_per_s, q.neighbours_per_s, q.bytes_per_s * 1e-9, q.ms,
                        q.neighbours > 0 ? q.candidates / q.neighbours : 0.0, 100 * q.bandwidth_fraction,
                        100 * q.flop_fraction);
        }
      }
    }

    // ---- grid sort ----------------------------------------------------------------------
    if (!sort_sizes.empty()) {
      xo.sizes = sort_sizes;
      xo.progress = progress;
      std::vector<SortBenchRow> rows;
      try {
        rows = bench_sort(*ctx, xo);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: sort benchmark failed: %s\n", e.what());
        any_failed = true;
      }
      std::printf("\nGrid sort of (cell, index) pairs, %u per cell on average, random cells; wall clock (submit to "
                  "wait), median of %d;\nGPU = sum of the sort's pass timestamps; std::sort on one host core in the "
                  "same run;\nbuild = hash + sort + ranges + reorder, wall clock:\n\n",
                  xo.particles_per_cell, xo.repeats);
      std::printf("%9s %11s | %10s %9s | %10s %9s | %10s %9s | %9s %9s %9s  %s\n", "pairs", "std::sort", "radix",
                  "GPU", "bitonic", "GPU", "counting", "GPU", "build rdx", "build bit", "build cnt", "check");
      std::printf("%9s %11s | %10s %9s | %10s %9s | %10s %9s | %9s %9s %9s\n", "", "ms", "ms", "ms", "ms", "ms",
                  "ms", "ms", "ms", "ms", "ms");
      json js = json::array();
      for (const auto& r : rows) {
        auto mk = [&](double ms) { return ms > 0 ? r.n / (ms * 1e3) : 0.0; };
        bool ok = r.bitonic.ok && r.counting.ok && r.radix.ok;
        any_failed |= !ok;
        std::printf("%9s %11.2f | %10.2f %9.2f | %10.2f %9.2f | %10.2f %9.2f | %9.2f %9.2f %9.2f  %s\n",
                    short_count(r.n).c_str(), r.std_sort_ms, r.radix.sort_ms, r.radix.sort_gpu_ms, r.bitonic.sort_ms,
                    r.bitonic.sort_gpu_ms, r.counting.sort_ms, r.counting.sort_gpu_ms, r.radix.build_ms,
                    r.bitonic.build_ms, r.counting.build_ms, ok ? "= std::sort" : "MISMATCH");
        auto method = [&](const SortMethodResult& m) {
          return json{{"sort_ms", m.sort_ms},         {"keys_per_s", mk(m.sort_ms) * 1e6},
                      {"sort_gpu_ms", m.sort_gpu_ms}, {"sort_pass_ms", pass_json(m.sort_pass_ms)},
                      {"grid_build_ms", m.build_ms},  {"grid_build_pass_ms", pass_json(m.build_pass_ms)},
                      {"equal_to_std_sort", m.ok}};
        };
        js.push_back({{"pairs", r.n}, {"cells", r.cells}, {"std_sort_ms", r.std_sort_ms},
                      {"std_sort_keys_per_s", mk(r.std_sort_ms) * 1e6}, {"bitonic", method(r.bitonic)},
                      {"counting", method(r.counting)}, {"radix", method(r.radix)}});
      }
      if (!rows.empty()) {
        std::printf("\nGPU ms by pass (one timestamped run each):\n");
        for (const auto& r : rows) {
          std::printf("  %s radix sort: %s\n", short_count(r.n).c_str(), pass_line(r.radix.sort_pass_ms).c_str());
          std::printf("  %s counting sort: %s\n", short_count(r.n).c_str(), pass_line(r.counting.sort_pass_ms).c_str());
          std::printf("  %s build, radix: %s\n", short_count(r.n).c_str(), pass_line(r.radix.build_pass_ms).c_str());
          std::printf("  %s build, bitonic: %s\n", short_count(r.n).c_str(), pass_line(r.bitonic.build_pass_ms).c_str());
        }
      }
      out["sort"] = js;
    }

    if (!a->json_path.empty()) {
      std::ofstream f(a->json_path);
      f << out.dump(2) << "\n";
      if (!f) {
        std::fprintf(stderr, "error: cannot write %s\n", a->json_path.c_str());
        return 2;
      }
    }
    return any_failed ? 1 : 0;
  };
  return c;
}

}  // namespace vksph::cli
