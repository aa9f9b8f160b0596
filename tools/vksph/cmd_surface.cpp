// vksph surface RUN_DIR|FILE.pvd|FILE.vtu [-o OUT] [--spacing S] [--format vtp|ply|obj|stl]
//               [--kernel isotropic|anisotropic] [...]
// Marching-cubes surfaces of particle frames (DESIGN.md §3.1, §3.2; engine/surface).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <regex>

#include "engine/gpu/context.h"
#include "engine/surface/surface.h"
#include "io/atomic_file.h"
#include "io/frame_writer.h"
#include "io/mesh.h"
#include "io/pvd.h"
#include "io/run_dir.h"
#include "io/vtu.h"
#include "tools/vksph/commands.h"

namespace vksph::cli {
namespace {

namespace fs = std::filesystem;

struct SurfaceArgs {
  std::string input, out, device, kernel = "isotropic";
  std::vector<std::string> formats;
  std::optional<double> spacing;
  double support = 2.0, cell = 0.5, iso = 0.6, centre_smoothing = 0.0;
  bool velocity = false, force = false, pass_times = false;
  int smooth = 0;
  uint64_t min_component = 0;
};

// Bad input: exit status 2, one line, nothing written.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Job {
  uint64_t index;
  double time;
  std::string vtu;  // input frame
};

// Particle positions (and velocities) of a frame, leaving out particles flagged inactive.
void frame_particles(const io::Frame& f, bool want_velocity, const std::string& path, std::vector<double>& x,
                     std::vector<double>& v) {
  const io::PointArray* active = nullptr;
  const io::PointArray* vel = nullptr;
  for (const auto& a : f.arrays) {
    if (a.name == "active" && a.components == 1) active = &a;
    if (a.name == "velocity" && a.components == 3) vel = &a;
  }
  if (want_velocity && !vel && f.count() > 0)
    throw BadInput(path + ": --velocity needs a 3-component point array 'velocity'");
  x.clear();
  v.clear();
  for (size_t i = 0; i < f.count(); ++i) {
    if (active) {
      bool on = active->type == io::PointArray::Type::real ? active->real[i] != 0.0 : active->integer[i] != 0;
      if (!on) continue;
    }
    for (int a = 0; a < 3; ++a) {
      x.push_back(f.points[3 * i + a]);
      if (want_velocity) v.push_back(vel->type == io::PointArray::Type::real ? vel->real[3 * i + a] : double(vel->integer[3 * i + a]));
    }
  }
}

std::string params_json(const surface::Parameters& p, const SurfaceArgs& a, const std::vector<io::MeshFormat>& fmts) {
  nlohmann::json j;
  j["spacing"] = p.spacing;
  j["support"] = p.support;
  j["cell"] = p.cell;
  j["iso"] = p.iso;
  j["velocity"] = p.velocity;
  j["kernel"] = surface::kernel_name(p.kernel);
  if (p.kernel == surface::Kernel::anisotropic) j["centre_smoothing"] = p.anisotropy.lambda;
  j["smooth"] = a.smooth;
  j["min_component"] = a.min_component;
  std::vector<std::string> f;
  for (auto m : fmts) f.push_back(io::mesh_extension(m));
  j["formats"] = f;
  j["version"] = VKSPH_VERSION;
  return j.dump(2) + "\n";
}

uint64_t index_of(const std::string& file, uint64_t fallback) {
  static const std::regex re("frame_([0-9]+)\\.vtu$");
  std::smatch m;
  return std::regex_search(file, m, re) ? std::stoull(m[1].str()) : fallback;
}

}  // namespace

Command surface_command() {
  auto a = std::make_shared<SurfaceArgs>();
  Command c;
  c.add_fn = [a](CLI::App& app) {
    auto* sub = app.add_subcommand("surface", "marching-cubes surfaces of a run, a PVD series or one VTU");
    sub->add_option("input", a->input, "run directory, PVD series or one VTU file")->required();
    sub->add_option("-o,--output", a->out,
                    "series: output directory (default: the run's); one VTU: the mesh file (.vtp/.ply/.obj/.stl)");
    sub->add_option("--spacing", a->spacing, "particle spacing [m] (default: fluid.spacing of the run's run.json)");
    sub->add_option("--format", a->formats, "series: extra formats per frame (ply, obj, stl) besides vtp; one VTU: the format")
        ->delimiter(',');
    sub->add_option("--support", a->support, "kernel support radius, in spacings (default 2)");
    sub->add_option("--cell", a->cell, "marching-cubes cell size, in spacings (default 0.5)");
    sub->add_option("--iso", a->iso, "iso value of the normalised density, 1 = bulk fluid (default 0.6)");
    sub->add_option("--kernel", a->kernel,
                    "isotropic (SPH density) or anisotropic (Yu & Turk 2013: flat, smooth free surfaces)");
    sub->add_option("--centre-smoothing", a->centre_smoothing,
                    "anisotropic: Laplacian smoothing lambda of the kernel centres, 0..1 (default 0; Yu & Turk use 0.9)");
    sub->add_flag("--velocity", a->velocity, "interpolate the particle velocity at the vertices");
    sub->add_option("--smooth", a->smooth, "Taubin smoothing iterations (default 0)");
    sub->add_option("--min-component", a->min_component,
                    "remove connected pieces with fewer triangles than this (default 0: keep all)");
    sub->add_flag("--force", a->force, "recompute frames that are already written");
    sub->add_flag("--pass-times", a->pass_times, "print GPU milliseconds per pass (timestamps; slower on lavapipe)");
    sub->add_option("--device", a->device, "Vulkan device index or name (see vksph devices; also VKSPH_DEVICE)");
    return sub;
  };
  c.run = [a]() -> int {
    surface::Parameters p;
    std::vector<Job> jobs;
    std::vector<io::MeshFormat> formats;
    std::string out_dir, single_out;
    bool series = false;
    try {
      // ---- input: run directory, PVD or VTU -----------------------------------------------
      std::string pvd, base_dir;
      std::error_code ec;
      if (fs::is_directory(a->input, ec)) {
        pvd = a->input + "/particles.pvd";
        if (!fs::is_regular_file(pvd, ec)) throw BadInput(a->input + ": not a vksph run directory (no particles.pvd)");
        base_dir = a->input;
      } else if (!fs::is_regular_file(a->input, ec)) {
        throw BadInput(a->input + ": no such file or directory");
      } else if (fs::path(a->input).extension() == ".pvd") {
        pvd = a->input;
        base_dir = fs::path(a->input).parent_path().string();
      } else if (fs::path(a->input).extension() == ".vtu") {
        base_dir = fs::path(a->input).parent_path().string();
      } else {
        throw BadInput(a->input + ": expected a run directory, a .pvd or a .vtu file");
      }
      if (base_dir.empty()) base_dir = ".";
      series = !pvd.empty();

      // ---- spacing: --spacing, else the run's run.json ---------------------------------------
      if (fs::is_regular_file(base_dir + "/run.json", ec)) {
        nlohmann::json info;
        try {
          info = io::read_run_json(base_dir);
        } catch (const std::exception& e) {
          throw BadInput(e.what());
        }
        const auto& scene = info.contains("scene") ? info["scene"] : nlohmann::json::object();
        if (scene.contains("simulation") && scene["simulation"].value("dimension", 3) == 2)
          throw BadInput(base_dir + "/run.json: a 2D run has no surface (vksph surface needs a 3D run)");
        if (!a->spacing && scene.contains("fluid") && scene["fluid"].contains("spacing"))
          p.spacing = scene["fluid"]["spacing"].get<double>();
      }
      if (a->spacing) p.spacing = *a->spacing;
      if (p.spacing == 0.0 && !a->spacing)
        throw BadInput(a->input + ": no run.json beside it to take the particle spacing from: give --spacing S (m)");
      p.support = a->support;
      p.cell = a->cell;
      p.iso = a->iso;
      p.velocity = a->velocity;
      try {
        p.kernel = surface::kernel_from_name(a->kernel);
        p.anisotropy.lambda = a->centre_smoothing;
        if (p.kernel != surface::Kernel::anisotropic && a->centre_smoothing != 0.0)
          throw std::invalid_argument("centre-smoothing needs --kernel anisotropic");
        surface::validate(p);
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string("error: --") + e.what());
      }
      if (a->smooth < 0) throw BadInput("error: --smooth must be >= 0");
      try {
        for (const auto& f : a->formats) formats.push_back(io::mesh_format(f));
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string("error: --format: ") + e.what());
      }

      // ---- the frames and where they go ---------------------------------------------------
      if (series) {
        std::vector<io::PvdEntry> entries;
        try {
          entries = io::PvdSeries::read_pvd(pvd);
        } catch (const std::exception& e) {
          throw BadInput(e.what());
        }
        const std::string dir = fs::path(pvd).parent_path().string().empty() ? "." : fs::path(pvd).parent_path().string();
        for (size_t i = 0; i < entries.size(); ++i) {
          std::string file = dir + "/" + entries[i].file;
          if (fs::path(file).extension() != ".vtu") throw BadInput(pvd + ": entry " + entries[i].file + " is not a .vtu file");
          jobs.push_back({index_of(entries[i].file, i), entries[i].time, file});
        }
        out_dir = a->out.empty() ? dir : a->out;
        if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
          throw BadInput(out_dir + ": -o for a series must be a directory");
        // vtp always, the extras beside it
        formats.erase(std::remove(formats.begin(), formats.end(), io::MeshFormat::vtp), formats.end());
        formats.insert(formats.begin(), io::MeshFormat::vtp);
      } else {
        jobs.push_back({index_of(a->input, 0), 0.0, a->input});
        if (formats.size() > 1) throw BadInput("error: one VTU gives one mesh: give one --format");
        if (!a->out.empty()) {
          try {
            io::MeshFormat f = io::mesh_format(a->out);
            if (!formats.empty() && formats[0] != f)
              throw BadInput("error: -o " + a->out + " does not match --format " + io::mesh_extension(formats[0]));
            formats = {f};
          } catch (const std::invalid_argument& e) {
            throw BadInput("error: -o " + a->out + ": " + e.what());
          }
          single_out = a->out;
        } else {
          if (formats.empty()) formats = {io::MeshFormat::vtp};
          single_out = (fs::path(a->input).parent_path() / fs::path(a->input).stem()).string() + "." +
                       io::mesh_extension(formats[0]);
        }
      }
    } catch (const BadInput& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }

    // ---- resume: skip frames written with the same parameters ------------------------------
    const std::string pjson = params_json(p, *a, formats);
    std::vector<bool> done(jobs.size(), false);
    std::optional<io::PvdSeries> out_pvd;
    std::error_code ec;
    if (series && !a->force) {
      std::string old;
      try {
        old = io::read_file(out_dir + "/surface/parameters.json");
      } catch (const std::exception&) {
      }
      if (old == pjson)
        for (size_t i = 0; i < jobs.size(); ++i) {
          bool all = true;
          for (auto f : formats)
            all = all && fs::is_regular_file(out_dir + "/surface/" + io::frame_stem(jobs[i].index) + "." + io::mesh_extension(f), ec);
          done[i] = all;
        }
    }

    // ---- read every pending frame once first: malformed input writes nothing ---------------
    size_t pending = 0;
    for (size_t i = 0; i < jobs.size(); ++i) {
      if (done[i]) continue;
      ++pending;
      try {
        io::Frame f = io::read_vtu(jobs[i].vtu);
        std::vector<double> x, v;
        frame_particles(f, p.velocity, jobs[i].vtu, x, v);
        if (!series) jobs[i].time = f.time;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
      }
    }

    try {
      gpu::ContextOptions co;
      co.device = a->device;
      std::unique_ptr<gpu::Context> ctx;
      try {
        ctx = std::make_unique<gpu::Context>(co);
      } catch (const gpu::DeviceSelectionError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
      }
      surface::Reconstructor rec(*ctx, p);
      rec.set_timing(a->pass_times);
      if (series) {
        fs::create_directories(out_dir + "/surface");
        out_pvd.emplace(out_dir + "/surface.pvd");
      }
      const bool tty = isatty(2);
      auto t_start = std::chrono::steady_clock::now();
      size_t processed = 0;
      surface::MeshReport last{};
      if (series) {
        io::write_file_atomic(out_dir + "/surface/parameters.json", pjson);
        // the series is rebuilt in input order: frames kept from an earlier call are re-listed at once
        out_pvd->truncate_after(-std::numeric_limits<double>::infinity());
      }
      for (size_t i = 0; i < jobs.size(); ++i) {
        if (done[i]) {
          if (series) out_pvd->add(jobs[i].time, "surface/" + io::frame_stem(jobs[i].index) + ".vtp");
          continue;
        }
        io::Frame f = io::read_vtu(jobs[i].vtu);
        std::vector<double> x, v;
        frame_particles(f, p.velocity, jobs[i].vtu, x, v);
        surface::Mesh m = rec.reconstruct(x, v);
        if (a->min_component > 1) surface::remove_small_components(m, a->min_component);
        if (a->smooth > 0) surface::taubin_smooth(m, a->smooth);
        if (series) {
          for (auto fmt : formats)
            io::write_mesh(out_dir + "/surface/" + io::frame_stem(jobs[i].index) + "." + io::mesh_extension(fmt), m, fmt,
                           jobs[i].time);
          out_pvd->add(jobs[i].time, "surface/" + io::frame_stem(jobs[i].index) + ".vtp");
        } else {
          io::write_mesh(single_out, m, formats[0], jobs[i].time);
        }
        ++processed;
        last = surface::analyse(m);
        if (a->pass_times)
          for (const auto& [pass, ms] : rec.stats().pass_ms) std::printf("  %-28s %9.2f ms\n", pass.c_str(), ms);
        if (tty) {
          double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
          double eta = el / processed * double(pending - processed);
          std::fprintf(stderr, "\rsurface: frame %zu/%zu (t = %.4g s), %llu particles, %llu triangles, %.2f s/frame, ETA %.0f s   ",
                       processed, pending, jobs[i].time, (unsigned long long)rec.stats().particles,
                       (unsigned long long)last.triangles, el / processed, eta);
        }
      }
      if (tty && processed) std::fprintf(stderr, "\n");
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      if (series) {
        std::printf("surface: %zu frames (%zu already done), %.1f s wall\nseries: %s\n", processed,
                    jobs.size() - pending, wall, fs::absolute(out_dir + "/surface.pvd").lexically_normal().c_str());
      } else {
        const auto& st = rec.stats();
        std::printf("surface: %llu particles (%s kernels) -> %llu vertices, %llu triangles, %llu pieces, %s, %.2f s\n"
                    "reconstruct %.1f ms after %.0f ms compiling passes (kernel shapes %.1f ms, band %.1f ms: %llu bricks, field+classify %.1f ms, emit %.1f ms, download %.1f ms)\n"
                    "mesh: %s\n",
                    (unsigned long long)st.particles, surface::kernel_name(p.kernel), (unsigned long long)last.vertices,
                    (unsigned long long)last.triangles, (unsigned long long)last.components,
                    last.closed() ? "closed" : "open", wall, st.total_ms, rec.pipeline_ms(), st.gpu_anisotropy_ms, st.band_ms, (unsigned long long)st.bricks,
                    st.gpu_field_ms, st.gpu_emit_ms, st.download_ms, single_out.c_str());
      }
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: surface: %s\n", e.what());
      return 1;
    }
  };
  return c;
}

}  // namespace vksph::cli
