#include "tools/app/bench.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "engine/gpu/primitives.h"
#include "engine/grid.h"
#include "engine/model.h"
#include "engine/simulation.h"

namespace vksph {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of the calling thread [ms]: on lavapipe the device work runs on other threads.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double sum_of(const std::map<std::string, double>& m) {
  double t = 0;
  for (const auto& [k, v] : m) t += v;
  return t;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// Lattice points of spacing dx in the scene's fluid shapes (particles.cpp's rule for boxes).
double lattice_points(const Scene& s, double dx) {
  const int d = s.simulation.dimension;
  double n = 0;
  for (const auto& b : s.fluid.boxes) {
    double c = 1;
    for (int a = 0; a < d; ++a) c *= std::floor((b.max[a] - b.min[a]) / dx + 1e-6);
    n += std::max(c, 0.0);
  }
  for (const auto& sp : s.fluid.spheres)
    n += (d == 3 ? 4.0 / 3.0 * M_PI : M_PI) * std::pow(sp.radius / dx, d);
  return n;
}

}  // namespace

double spacing_for_particles(const Scene& s, uint64_t target) {
  const int d = s.simulation.dimension;
  double volume = 0;  // only for the bracket of the search
  for (const auto& sp : s.fluid.spheres) volume += (d == 3 ? 4.0 / 3.0 * M_PI : M_PI) * std::pow(sp.radius, d);
  for (const auto& b : s.fluid.boxes) {
    double v = 1;
    for (int a = 0; a < d; ++a) v *= b.max[a] - b.min[a];
    volume += v;
  }
  if (volume <= 0 || target == 0) throw std::invalid_argument(s.source + ": the scene has no fluid volume");
  double guess = std::pow(volume / double(target), 1.0 / d);
  // Largest spacing whose lattice holds at least target particles (the count falls with dx).
  double lo = guess / 4, hi = guess * 4;
  for (int it = 0; it < 80; ++it) {
    double mid = 0.5 * (lo + hi);
    (lattice_points(s, mid) >= double(target) ? lo : hi) = mid;
  }
  return lo;
}

bool is_grid_pass(const std::string& p) {
  static const char* names[] = {"hash_particles", "bitonic_sort",    "count_cells",      "scan_blocks",
                                "scan_block_sums", "add_block_offsets", "scatter_cells", "rank_cells",
                                "find_cell_ranges", "reorder_particles", "radix_count_digits",
                                "radix_scatter_digits"};
  for (const char* n : names)
    if (p == n) return true;
  return false;
}

namespace {

// GPU ms of one dispatch of a probe: the best of a few timed runs after an untimed one (wall
// clock where the device has no timestamps).
template <class Push>
double probe_ms(gpu::Context& ctx, const gpu::Pipeline& pipe, const gpu::Bindings& set, const Push& push,
                uint64_t invocations) {
  gpu::Stream s(ctx, true);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    s.reset_timing();
    s.set_timing(k > 0);
    s.begin();
    s.dispatch(pipe, set, push, invocations);
    auto t0 = Clock::now();
    s.submit_and_wait();
    double wall = ms_since(t0);
    if (k == 0) continue;
    auto it = s.pass_ms().find(pipe.name());
    best = std::min(best, it != s.pass_ms().end() && it->second > 0 ? it->second : wall);
  }
  return best;
}

}  // namespace

DeviceLimits measure_device_limits(gpu::Context& ctx) {
  DeviceLimits L;
  // Copy: at least 128 MiB (past the last-level caches), doubled until it takes 1 ms, up to 1 GiB.
  for (uint64_t bytes = 128ull << 20;; bytes *= 2) {
    gpu::Buffer src(ctx, bytes, "bench_copy_src"), dst(ctx, bytes, "bench_copy_dst");
    gpu::Bindings set(ctx);
    set.bind(gpu::B_DATA, src).bind(gpu::B_BLOCKS, dst);
    gpu::Stream fill(ctx);
    fill.begin();
    fill.fill(src, 0x3f800000u);  // 1.0f: ordinary numbers, not denormals
    fill.submit_and_wait();
    gpu::StepPush p{};
    p.n = uint32_t(bytes / 16);
    double ms = probe_ms(ctx, ctx.pipeline("bench_copy_bandwidth"), set, p, p.n);
    L.copy_bytes = 2.0 * double(bytes);
    L.copy_bytes_per_s = L.copy_bytes / (ms * 1e-3);
    if (ms >= 1.0 || bytes >= (1ull << 30)) break;
  }
  // FMA: 256 rounds of 8 vec4 FMAs per invocation, invocations doubled until it takes 2 ms.
  const uint32_t rounds = 256;
  for (uint64_t n = 16384;; n *= 2) {
    gpu::Buffer dst(ctx, n * 16, "bench_fma_out");
    gpu::Bindings set(ctx);
    set.bind(gpu::B_BLOCKS, dst);
    gpu::BenchFmaPush p{};
    p.n = uint32_t(n);
    p.rounds = rounds;
    double ms = probe_ms(ctx, ctx.pipeline("bench_fma_rate"), set, p, n);
    L.fma_flops = double(n) * rounds * 8 * 4 * 2;
    L.fma_flops_per_s = L.fma_flops / (ms * 1e-3);
    if (ms >= 2.0 || n >= (1ull << 26)) break;
  }
  return L;
}

namespace {

// Host counts of one neighbour loop (the shaders' NEIGHBOUR_LOOP: the 3^d cells around the
// particle's cell, periodic axes wrapped, each cell's particles tested against the support).
struct LoopCounts {
  double particles = 0, cells = 0, candidates = 0, neighbours = 0;
  double edge = 0;  // candidates within 1e-4 H^2 of the support (float32 may put them either side)
};

class HostGrid {
 public:
  HostGrid(const Model& m, const std::vector<double>& points) : m_(m), pts_(points) {
    const size_t n = points.size() / 3;
    start_.assign(size_t(m.cell_count) + 1, 0);
    std::vector<uint32_t> key(n);
    for (size_t i = 0; i < n; ++i) {
      key[i] = key_of(cell_of(&points[3 * i]));
      if (key[i] != gpu::KEY_OUTSIDE) ++start_[key[i] + 1];
    }
    for (size_t c = 0; c < m.cell_count; ++c) start_[c + 1] += start_[c];
    order_.resize(start_.back());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < n; ++i)
      if (key[i] != gpu::KEY_OUTSIDE) order_[fill[key[i]]++] = uint32_t(i);
  }

  std::array<int, 3> cell_of(const double* x) const {
    std::array<int, 3> c{0, 0, 0};
    for (int a = 0; a < m_.dimension; ++a) c[a] = int(std::floor((x[a] - m_.grid_min[a]) / m_.cell_size[a]));
    return c;
  }
  uint32_t key_of(std::array<int, 3> c) const {
    for (int a = 0; a < 3; ++a) {
      int d = int(m_.grid_dims[a]);
      if (m_.periodic_mask >> a & 1u) c[a] = c[a] < 0 ? c[a] + d : c[a] >= d ? c[a] - d : c[a];
      else if (c[a] < 0 || c[a] >= d) return gpu::KEY_OUTSIDE;
    }
    return uint32_t(c[0]) + m_.grid_dims[0] * (uint32_t(c[1]) + m_.grid_dims[1] * uint32_t(c[2]));
  }

  // The loop of a particle at x over this grid; neighbours_out: its neighbours (may be null).
  void scan(const double* x, LoopCounts& out, uint32_t* neighbours_out = nullptr) const {
    const double h2 = m_.support * m_.support;
    auto c = cell_of(x);
    const int nz = m_.dimension == 3 ? 1 : 0;
    uint32_t nb = 0;
    out.particles += 1;
    for (int dz = -nz; dz <= nz; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          uint32_t k = key_of({c[0] + dx, c[1] + dy, c[2] + dz});
          if (k == gpu::KEY_OUTSIDE) continue;
          out.cells += 1;
          out.candidates += start_[k + 1] - start_[k];
          for (uint32_t s = start_[k]; s < start_[k + 1]; ++s) {
            const double* y = &pts_[3 * size_t(order_[s])];
            double r2 = 0;
            for (int a = 0; a < m_.dimension; ++a) {
              double d = x[a] - y[a];
              if (m_.periodic_mask >> a & 1u) {
                double len = m_.scene.domain.max[a] - m_.scene.domain.min[a];
                d -= len * std::round(d / len);
              }
              r2 += d * d;
            }
            if (r2 < h2) ++nb;
            if (std::abs(r2 - h2) < 1e-4 * h2) out.edge += 1;
          }
        }
    out.neighbours += nb;
    if (neighbours_out) *neighbours_out = nb;
  }

 private:
  const Model& m_;
  const std::vector<double>& pts_;
  std::vector<uint32_t> start_, order_;
};

// One row of the roofline table: which loops the pass runs and what it reads per neighbour.
struct NeighbourPassRow {
  const char* pass;
  bool fluid_grid, boundary_grid;     // the fluid particles' loops over these grids
  bool walls_over_fluid;              // compute_wall_pressure: wall particles over the fluid grid
  int fluid_reals, boundary_reals;    // reals read per neighbour beyond its position
  bool listed = false;                // reads the step's neighbour lists where the model has them
  bool writes_lists = false;          // build_neighbour_lists: writes a slot per neighbour
};

// From the shaders' loop bodies (shaders/*.comp, [j] reads).
const NeighbourPassRow kNeighbourPasses[] = {
    {"build_neighbour_lists", true, true, false, 0, 0, false, true},
    {"compute_density", true, true, false, 0, 2, true},        // boundary_pressure (walls' own density)
    {"compute_forces", true, true, false, 6, 2, true},         // velocity, density, pressure; boundary_pressure
    {"compute_wall_pressure", false, false, true, 0, 0},
    {"count_neighbours", true, false, false, 0, 0},
    {"pcisph_correct_pressure", true, true, false, 0, 0},      // (predicted positions: the grid)
    {"pcisph_pressure_force", true, true, false, 2, 0, true},  // density, pressure
    {"dfsph_compute_factor", true, true, false, 0, 0, true},
    {"dfsph_density_error", true, true, false, 4, 0, true},    // velocity
    {"dfsph_divergence_error", true, true, false, 4, 0, true},
    {"dfsph_correct_velocity", true, true, false, 2, 0, true}, // kappa, density
    {"pcisph_wall_pressure", false, false, true, 0, 0},
    {"build_wall_neighbour_lists", false, false, true, 0, 0, false, true},
    {"dfsph_wall_factor", false, false, true, 0, 0, true},     // (its wall-over-wall loop is not counted)
    {"dfsph_wall_error", false, false, true, 4, 0, true},      // velocity
};

// Dispatches per step of each pass, from a step's compacted pass list (Simulation::
// recorded_step_passes): "p", "p x3", and "LABEL xA..B [p, q x2]" for a loop, whose body counts
// once per iteration that ran (the divergence-free loop's from its own column).
void add_executions(const std::vector<std::string>& passes, double iterations, double divergence_iterations,
                    std::map<std::string, double>& out) {
  auto add = [&](const std::string& item, double times) {
    size_t x = item.rfind(" x");
    double n = 1;
    std::string name = item;
    if (x != std::string::npos && x + 2 < item.size() && std::isdigit(static_cast<unsigned char>(item[x + 2]))) {
      n = std::stod(item.substr(x + 2));
      name = item.substr(0, x);
    }
    out[name] += n * times;
  };
  for (const auto& e : passes) {
    size_t open = e.find(" ["), close = e.rfind(']');
    if (open == std::string::npos || close == std::string::npos || close < open) {
      add(e, 1);
      continue;
    }
    double times = e.find("divergence") < open ? divergence_iterations : iterations;
    std::string body = e.substr(open + 2, close - open - 2);
    for (size_t b = 0; b <= body.size();) {
      size_t c = body.find(", ", b);
      add(body.substr(b, c == std::string::npos ? std::string::npos : c - b), times);
      if (c == std::string::npos) break;
      b = c + 2;
    }
  }
}

}  // namespace

StepBenchResult bench_steps(gpu::Context& ctx, const Scene& scene_in, const StepBenchOptions& opt,
                            const DeviceLimits* limits) {
  StepBenchResult r;
  auto say = [&](const std::string& m) {
    if (opt.progress) opt.progress(m);
  };
  // Neighbours are counted through the `neighbours` output field; its buffer stays out of the
  // memory figures, which are those of the scene as given.
  Scene scene = scene_in;
  if (!scene.wants_field("neighbours")) scene.output.fields.push_back("neighbours");
  r.spacing = scene.fluid.spacing;
  Model model, plain;
  try {
    model = make_model(scene);
    plain = make_model(scene_in);
  } catch (const ModelError& e) {
    r.status = "not available: " + first_line(e.what());
    return r;
  }
  try {
    auto t0 = Clock::now();
    Simulation sim(ctx, model, true);
    r.fluid = sim.fluid_count();
    r.boundary = sim.boundary_count();
    say("set up " + std::to_string(r.fluid) + " fluid + " + std::to_string(r.boundary) + " boundary particles");
    sim.initialize();
    r.setup_s = ms_since(t0) * 1e-3;
    Plan plan = make_plan(plain, r.fluid, r.boundary, ctx.workgroup_size());
    r.bytes_per_particle = plan.fluid_bytes_per_particle();
    r.device_bytes = plan.total_bytes();
    r.step_passes = plan.step_passes;
    r.workgroup_size = ctx.workgroup_size();

    // The simulation timestamps a step when its step counter is a multiple of 8: the counter is
    // set so that warm-up and measured steps run without timestamps and the timed steps with them.
    auto one_step = [&](bool timed, double* wall_ms, double* cpu_ms, double* dt_out) -> bool {
      double before = sum_of(sim.pass_ms());
      size_t keys = sim.pass_ms().size();
      sim.set_clock(sim.time(), timed ? 0 : 1);
      double dt = sim.next_dt().dt;
      double c0 = thread_cpu_ms();
      auto w0 = Clock::now();
      sim.step(dt);
      if (wall_ms) *wall_ms = ms_since(w0);
      if (cpu_ms) *cpu_ms = thread_cpu_ms() - c0;
      if (dt_out) *dt_out = dt;
      if (sim.stats().bad_pass) throw std::runtime_error(std::string("non-finite values in ") +
                                                         bad_pass_name(sim.stats().bad_pass));
      return sum_of(sim.pass_ms()) != before || sim.pass_ms().size() != keys;
    };
    say("warm-up: " + std::to_string(opt.warmup) + " steps");
    for (int i = 0; i < opt.warmup; ++i) one_step(false, nullptr, nullptr, nullptr);
    std::vector<double> wall, cpu;
    double sim_time = 0, iterations = 0;
    say("measuring " + std::to_string(opt.steps) + " steps");
    for (int i = 0; i < opt.steps; ++i) {
      double w, c, dt;
      bool was_timed = one_step(false, &w, &c, &dt);
      if (was_timed) continue;  // a step the simulation timed anyway is not a plain step
      wall.push_back(w);
      cpu.push_back(c);
      sim_time += dt;
      iterations += sim.stats().solver.iterations;
    }
    r.steps = static_cast<int>(wall.size());
    if (!wall.empty()) {
      r.ms_per_step_median = median(wall);
      r.ms_per_step_mean = std::accumulate(wall.begin(), wall.end(), 0.0) / wall.size();
      r.ms_per_step_min = *std::min_element(wall.begin(), wall.end());
      r.host_ms_per_step = std::accumulate(cpu.begin(), cpu.end(), 0.0) / cpu.size();
      r.updates_per_s = r.ms_per_step_median > 0 ? r.fluid / (r.ms_per_step_median * 1e-3) : 0;
      double wall_s = std::accumulate(wall.begin(), wall.end(), 0.0) * 1e-3;
      r.sim_s_per_wall_s = wall_s > 0 ? sim_time / wall_s : 0;
      r.mean_dt = sim_time / wall.size();
      r.mean_iterations = iterations / wall.size();
    }

    say("timing passes: " + std::to_string(opt.timed_steps) + " steps with GPU timestamps");
    std::map<std::string, double> before = sim.pass_ms();
    std::vector<double> timed_wall;
    std::map<std::string, double> executions;  // summed over the timed steps
    const auto columns = sim.solver().log_columns();
    const auto div_col = std::find(columns.begin(), columns.end(), std::string("divergence_iterations"));
    for (int i = 0; i < opt.timed_steps; ++i) {
      double w;
      if (!one_step(true, &w, nullptr, nullptr)) continue;
      timed_wall.push_back(w);
      const auto& st = sim.stats().solver;
      size_t dc = size_t(div_col - columns.begin());
      double div_it = div_col != columns.end() && dc < st.columns.size() ? st.columns[dc] : 0.0;
      add_executions(sim.recorded_step_passes(), st.iterations, div_it, executions);
    }
    r.timed_steps = static_cast<int>(timed_wall.size());
    if (r.timed_steps > 0) {
      for (const auto& [k, v] : sim.pass_ms()) {
        double d = (v - (before.count(k) ? before.at(k) : 0.0)) / r.timed_steps;
        r.pass_ms[k] = d;
        r.gpu_ms_per_step += d;
        if (is_grid_pass(k)) r.grid_ms_per_step += d;
      }
      r.timed_ms_per_step = median(timed_wall);
    }

    io::Frame fr = sim.frame(0);
    for (const auto& a : fr.arrays)
      if (a.name == "neighbours" && !a.integer.empty())
        r.mean_neighbours = std::accumulate(a.integer.begin(), a.integer.end(), 0.0) / double(a.integer.size());

    // The roofline of each neighbour pass: host counts of the loops on this step's particles.
    if (limits && r.timed_steps > 0) {
      say("roofline: counting candidates and neighbours on the host");
      std::vector<double> wall_points;
      if (r.boundary > 0) wall_points = sim.boundary_frame().points;
      HostGrid fluid_grid(model, fr.points), wall_grid(model, wall_points);
      LoopCounts ff, fb, bf;
      for (size_t i = 0; i < fr.count(); ++i) {
        fluid_grid.scan(&fr.points[3 * i], ff);
        if (r.boundary > 0) wall_grid.scan(&fr.points[3 * i], fb);
      }
      for (size_t i = 0; i < wall_points.size() / 3; ++i) {
        LoopCounts one;
        uint32_t nb = 0;
        fluid_grid.scan(&wall_points[3 * i], one, &nb);
        if (nb == 0) continue;  // only walls with fluid in reach are in the pressured list
        bf.particles += one.particles, bf.cells += one.cells, bf.candidates += one.candidates,
            bf.neighbours += one.neighbours;
      }
      r.roofline_fluid_neighbours = fr.count() ? ff.neighbours / double(fr.count()) : 0;
      r.roofline_fluid_edge_pairs = fr.count() ? ff.edge / double(fr.count()) : 0;
      const double real = model.scene.simulation.precision == Precision::float64 ? 8 : 4;
      const double test_flops = 3.0 * model.dimension - 1.0;  // r = x_i - x_j, r . r
      for (const auto& row : kNeighbourPasses) {
        auto t = r.pass_ms.find(row.pass);
        auto e = executions.find(row.pass);
        if (t == r.pass_ms.end() || e == executions.end() || t->second <= 0) continue;
        NeighbourPassRoofline q;
        q.pass = row.pass;
        q.executions = e->second / r.timed_steps;
        double own = 0, cells = 0;
        // a listed loop's candidates are its list's entries (every one a neighbour; the host takes no
        // particle to overflow its slots), each a 4-byte index before the position
        const bool listed = row.listed && model.neighbour_lists;
        auto take = [&](const LoopCounts& c, int extra_reals, bool own_position) {
          if (own_position) own += c.particles;
          cells += listed ? 0 : c.cells;
          q.candidates += listed ? c.neighbours : c.candidates;
          q.neighbours += c.neighbours;
          q.bytes += (listed ? (4 + 4 * real) * c.neighbours : 4 * real * c.candidates) + extra_reals * real * c.neighbours;
          if (row.writes_lists) q.bytes += 4 * c.neighbours;  // the slots written
        };
        if (row.fluid_grid) take(ff, row.fluid_reals, true);
        if (row.boundary_grid && r.boundary > 0) take(fb, row.boundary_reals, !row.fluid_grid);
        if (row.walls_over_fluid) take(bf, row.fluid_reals, true);
        // the particle's own position, the cells' ranges (a listed loop: its two counts instead)
        q.bytes += 4 * real * own + 8 * cells + (listed ? 8 * own : 0);
        q.candidates *= q.executions, q.neighbours *= q.executions, q.bytes *= q.executions;
        q.ms = t->second;
        const double s_per_step = q.ms * 1e-3;
        q.candidates_per_s = q.candidates / s_per_step;
        q.neighbours_per_s = q.neighbours / s_per_step;
        q.bytes_per_s = q.bytes / s_per_step;
        q.bandwidth_fraction = limits->copy_bytes_per_s > 0 ? q.bytes_per_s / limits->copy_bytes_per_s : 0;
        q.flop_fraction = limits->fma_flops_per_s > 0 ? q.candidates_per_s * test_flops / limits->fma_flops_per_s : 0;
        r.roofline.push_back(q);
      }
    }
  } catch (const ModelError& e) {
    r.status = "not available: " + first_line(e.what());
  } catch (const gpu::OutOfDeviceMemory& e) {
    r.status = "not available: " + first_line(e.what());
  } catch (const std::exception& e) {
    r.status = "failed: " + first_line(e.what());
  }
  return r;
}

namespace {

using PairList = std::vector<uint64_t>;  // key << 32 | index: std::sort order = (key, index) order

// Everything one grid build of n float32 particles needs: a cube of cells of size 1.
struct GridRig {
  uint32_t side;
  gpu::Buffer params, stats;
  ParticleBuffers particles;
  NeighbourGrid grid;
  gpu::Bindings set;
  PassConfig cfg;

  GridRig(gpu::Context& ctx, uint32_t n, uint32_t side_, GridSort sort)
      : side(side_), params(ctx, sizeof(gpu::SimParamsF), "bench_params"),
        stats(ctx, sizeof(gpu::Stats), "bench_stats"), particles(ctx, n, 4, "bench_"),
        grid(ctx, n, side_ * side_ * side_, sort, "bench_"), set(ctx) {
    gpu::SimParamsF p{};
    float s = float(side);
    p.domain_min = {0, 0, 0, 0};
    p.domain_max = {s, s, s, 0};
    p.grid_min = {0, 0, 0, 0};
    p.cell_size = {1, 1, 1, 0};
    p.support = 1;
    p.grid_dim_x = p.grid_dim_y = p.grid_dim_z = side;
    p.cell_count = side * side * side;
    p.fluid_count = n;
    params.upload(&p, sizeof p);
    set.bind(gpu::B_PARAMS, params).bind(gpu::B_POSITION, particles.position)
        .bind(gpu::B_VELOCITY, particles.velocity).bind(gpu::B_ID, particles.id)
        .bind(gpu::B_POSITION_SORTED, particles.position_sorted)
        .bind(gpu::B_VELOCITY_SORTED, particles.velocity_sorted).bind(gpu::B_ID_SORTED, particles.id_sorted)
        .bind(gpu::B_STATS, stats);
    grid.bind(set);
    cfg.spec = {{gpu::SPEC_DIMENSION, 3}, {gpu::SPEC_PERIODIC, 0}};
  }
};

// Uniform random positions in the cube, stored in cell order (as the previous step's reorder
// leaves them), with ids and zero velocities.
void upload_particles(GridRig& rig, uint32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, float(rig.side));
  std::vector<std::array<float, 4>> x(n);
  for (auto& p : x) p = {u(rng), u(rng), u(rng), 1.0f};
  auto key = [&](const std::array<float, 4>& p) {
    uint32_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::min<uint32_t>(uint32_t(p[a]), rig.side - 1);
    return c[0] + rig.side * (c[1] + rig.side * c[2]);
  };
  std::sort(x.begin(), x.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  std::vector<float> v(4ull * n, 0.0f);
  std::vector<uint32_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0u);
  rig.particles.position.upload(x.data(), 16ull * n);
  rig.particles.velocity.upload(v.data(), 16ull * n);
  rig.particles.id.upload(ids.data(), 4ull * n);
}

}  // namespace

std::vector<SortBenchRow> bench_sort(gpu::Context& ctx, const SortBenchOptions& opt) {
  std::vector<SortBenchRow> rows;
  auto say = [&](const std::string& m) {
    if (opt.progress) opt.progress(m);
  };
  const int reps = std::max(1, opt.repeats);
  for (uint32_t n : opt.sizes) {
    SortBenchRow row;
    row.n = n;
    row.cells = std::max<uint32_t>(1, n / std::max<uint32_t>(1, opt.particles_per_cell));
    say("sort: " + std::to_string(n) + " pairs in " + std::to_string(row.cells) + " cells");
    std::mt19937 rng(opt.seed + n);
    PairList pairs(n);
    for (uint32_t i = 0; i < n; ++i) pairs[i] = (uint64_t(rng() % row.cells) << 32) | i;

    // The host reference: std::sort on one core, same pairs.
    PairList want;
    std::vector<double> host;
    for (int k = 0; k < reps; ++k) {
      want = pairs;
      auto t0 = Clock::now();
      std::sort(want.begin(), want.end());
      host.push_back(ms_since(t0));
    }
    row.std_sort_ms = median(host);

    auto result_of = [&](GridSort m) -> SortMethodResult& {
      return m == GridSort::bitonic ? row.bitonic : m == GridSort::counting ? row.counting : row.radix;
    };
    auto name_of = [](GridSort m) {
      return m == GridSort::bitonic ? "bitonic" : m == GridSort::counting ? "counting" : "radix";
    };
    for (GridSort method : {GridSort::bitonic, GridSort::counting, GridSort::radix}) {
      SortMethodResult& res = result_of(method);
      NeighbourGrid grid(ctx, n, row.cells, method, "bench_");
      std::vector<uint32_t> keys(n), flat(2ull * grid.padded(), gpu::KEY_OUTSIDE);
      for (uint32_t i = 0; i < grid.padded(); ++i) flat[2ull * i + 1] = i;
      for (uint32_t i = 0; i < n; ++i) flat[2ull * i] = keys[i] = uint32_t(pairs[i] >> 32);
      grid.cell_key().upload(keys.data(), 4ull * n);
      gpu::Bindings set(ctx);
      grid.bind(set);
      gpu::Stream s(ctx, true);
      // One untimed run first (first-touch of the buffers), then the median of reps.
      std::vector<double> wall;
      for (int k = 0; k <= reps + 1; ++k) {
        bool timed = k == reps + 1;
        grid.pairs().upload(flat.data(), flat.size() * 4);
        s.set_timing(timed);
        s.begin();
        grid.record_sort(s, set);
        auto t0 = Clock::now();
        s.submit_and_wait();
        if (k > 0 && !timed) wall.push_back(ms_since(t0));
      }
      res.sort_ms = median(wall);
      res.sort_pass_ms = s.pass_ms();
      res.sort_gpu_ms = sum_of(res.sort_pass_ms);
      auto out = grid.pairs().read<uint32_t>(2ull * n);
      res.ok = true;
      for (uint32_t i = 0; i < n && res.ok; ++i)
        res.ok = out[2ull * i] == uint32_t(want[i] >> 32) && out[2ull * i + 1] == uint32_t(want[i]);
    }

    // The full grid build at about particles_per_cell particles per cell.
    const uint32_t side = std::max<uint32_t>(
        1, uint32_t(std::lround(std::cbrt(double(n) / std::max<uint32_t>(1, opt.particles_per_cell)))));
    for (GridSort method : {GridSort::bitonic, GridSort::counting, GridSort::radix}) {
      SortMethodResult& res = result_of(method);
      say(std::string("grid build: ") + std::to_string(n) + " particles, " + name_of(method));
      GridRig rig(ctx, n, side, method);
      upload_particles(rig, n, opt.seed + n);
      gpu::Stream s(ctx, true);
      std::vector<double> wall;
      for (int k = 0; k <= reps + 1; ++k) {
        bool timed = k == reps + 1;
        s.set_timing(timed);
        s.begin();
        s.fill(rig.stats, 0);
        rig.grid.record_build(s, rig.set, rig.cfg, rig.particles, 16);
        auto t0 = Clock::now();
        s.submit_and_wait();
        if (k > 0 && !timed) wall.push_back(ms_since(t0));
      }
      res.build_ms = median(wall);
      res.build_pass_ms = s.pass_ms();
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace vksph
