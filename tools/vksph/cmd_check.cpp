// vksph check SCENE.toml [--set K=V]...: validate, build the particles, print the plan.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/bodies.h"
#include "engine/gpu/context.h"
#include "engine/model.h"
#include "engine/probe_layout.h"
#include "engine/simulation.h"
#include "io/scene.h"
#include "tools/vksph/commands.h"

namespace vksph::cli {
namespace {

struct CheckArgs {
  std::string scene, device;
  std::vector<std::string> sets;
};

std::string mib(uint64_t b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f MiB", b / 1048576.0);
  return buf;
}

}  // namespace

Command check_command() {
  auto a = std::make_shared<CheckArgs>();
  Command c;
  c.add_fn = [a](CLI::App& app) {
    auto* sub = app.add_subcommand("check", "validate a scene and print its plan (no time stepping)");
    sub->add_option("scene", a->scene, "scene file (TOML)")->required();
    sub->add_option("--set", a->sets, "override a scene key: --set fluid.spacing=0.01 (repeatable)");
    sub->add_option("--device", a->device, "Vulkan device index or name");
    return sub;
  };
  c.run = [a](const Environment& env) -> int {
    try {
      Scene s = io::load_scene_file(a->scene, a->sets);
      Model m = make_model(s);
      gpu::ContextOptions co = context_options(env, a->device);
      co.need_float64 = s.simulation.precision == Precision::float64;
      gpu::Context ctx(co);
      Simulation sim(ctx, m);
      sim.initialize();
      const Plan& p = sim.plan();
      const auto& sc = m.scene;
      for (const auto& w : m.warnings) std::printf("%s\n", w.c_str());
      std::printf("scene      %s (hash %s)\n", s.source.c_str(), s.hash.c_str());
      std::printf("device     %s (%s)\n", ctx.info().name.c_str(), ctx.info().type.c_str());
      std::printf("model      %dD %s, kernel %s, %s, eos %s, boundary %s\n", m.dimension, name_of(sc.simulation.solver),
                  name_of(sc.simulation.kernel),
                  sc.simulation.precision == Precision::float64 ? "float64" : "float32",
                  sc.fluid.eos == Eos::tait ? "tait" : "linear",
                  m.boundary_particles ? "particles (Akinci 2012)" : "reflect");
      std::printf("particles  %u fluid, %u boundary (%d wall layers)\n", sim.fluid_count(), sim.boundary_count(),
                  m.wall_layers);
      std::printf("spacing    %g m, support %g m (h = %g m)\n", m.spacing, m.support, m.smoothing_length);
      if (m.hexagonal)
        std::printf("lattice    hexagonal (fluid.lattice): %d columns %g m apart, %d points %g m apart in a column, "
                    "odd columns raised by half\n",
                    m.hex_columns, m.hex_b, m.hex_rows, m.hex_a);
      if (!sc.domain.open.empty()) {
        std::printf("open faces");
        for (const auto& f : sc.domain.open) std::printf(" %s", f.c_str());
        std::printf(" (no walls; fluid leaving is outflow, log.csv column outflow)\n");
      }
      double g = std::sqrt(sc.simulation.gravity[0] * sc.simulation.gravity[0] +
                           sc.simulation.gravity[1] * sc.simulation.gravity[1] +
                           sc.simulation.gravity[2] * sc.simulation.gravity[2]);
      for (size_t k = 0; k < sc.bodies.size(); ++k) {
        const Body& b = sc.bodies[k];
        std::printf("body %zu     %s: %s, %zu boundary particles (%d layers), motion %s", k + 1, b.name.c_str(),
                    shape_name(b.shape), m.body_particles[k].size(), body_layers(m, b), motion_name(b.motion));
        if (b.motion == Motion::piston || b.motion == Motion::flap) {
          double kw = wave_number(2 * M_PI / b.period, b.depth, g);
          std::printf(", stroke %.6g m for H = %g m, T = %g s, h = %g m (wavelength %.6g m)",
                      b.motion == Motion::piston ? piston_stroke(b.wave_height, b.period, b.depth, g)
                                                 : flap_stroke(b.wave_height, b.period, b.depth, g),
                      b.wave_height, b.period, b.depth, 2 * M_PI / kw);
        }
        std::printf("\n");
      }
      std::printf("mass       %.9g kg, calibrated so the lattice starts at rest density (plain rho0 dx^%d "
                  "would give %.4f rho0)\n", m.mass, m.dimension, m.lattice_sum);
      std::printf("sound      c = %g m/s (%s), eos stiffness %g\n", m.speed_of_sound, m.speed_of_sound_source.c_str(),
                  m.eos_stiffness);
      std::printf("grid       %u x %u x %u = %u cells of %g x %g x %g m\n", m.grid_dims[0], m.grid_dims[1],
                  m.grid_dims[2], m.cell_count, m.cell_size[0], m.cell_size[1], m.dimension == 3 ? m.cell_size[2] : 0.0);
      if (m.neighbour_lists)
        std::printf("neighbours listed once a step (simulation.neighbour_lists), %u slots per fluid particle\n",
                    m.neighbour_capacity);
      else
        std::printf("neighbours through the grid in every loop (simulation.neighbour_lists off)\n");
      auto dt = sim.next_dt();
      std::printf("first dt   %g s, set by the %s limit\n", dt.dt, dt.limit.c_str());
      std::printf("viscosity  %s\n", m.viscosity_pass ? name_of(sc.fluid.viscosity_model) : "none (no viscosity pass)");
      for (const auto& line : sim.solver().describe()) std::printf("%s\n", line.c_str());
      std::printf("setup passes:");
      for (const auto& x : p.setup_passes) std::printf(" %s", x.c_str());
      std::printf("\nstep passes: ");
      for (const auto& x : p.step_passes) std::printf(" %s", x.c_str());
      std::printf("\nbuffers:\n");
      for (const auto& b : p.buffers)
        std::printf("  %-26s %12s%s\n", b.name.c_str(), mib(b.bytes).c_str(),
                    b.per_particle && p.fluid ? (" (" + std::to_string(b.bytes / p.fluid) + " B/particle)").c_str() : "");
      std::printf("device memory %s in all, %.1f B per fluid particle\n", mib(p.total_bytes()).c_str(),
                  p.fluid_bytes_per_particle());
      std::printf("output     every %g s to %g s: %zu frames; fields id velocity density pressure", sc.output.every,
                  sc.simulation.end_time, size_t(sc.simulation.end_time / sc.output.every + 1e-9) + 1);
      for (const auto& f : sc.output.fields) std::printf(" %s", f.c_str());
      std::printf("\n");
      if (const ProbeSampler* pr = sim.probes()) {
        // a sample time needs the states before and after the step that crosses it: 2 dt / every samples per step
        double sampled = 0;
        std::printf("probes     %zu, into probes.csv (on the device, read back every %u sampled steps)\n",
                    sc.probes.size(), ProbeSampler::kRingSlots);
        for (size_t i = 0; i < sc.probes.size(); ++i) {
          const auto& q = sc.probes[i];
          const double every = probe_interval(sc, q);
          sampled += std::min(1.0, 2 * dt.dt / every);
          std::printf("  %-16s %-8s at (%g, %g%s), every %g s (%g per s, about 1 in %.3g steps), %u points\n",
                      q.name.c_str(), name_of(q.kind), q.position[0], q.position[1],
                      m.dimension == 3 ? (", " + std::to_string(q.position[2])).c_str() : "", every, 1 / every,
                      std::max(1.0, every / dt.dt), pr->points().ranges[i][1]);
        }
        const double points = double(pr->points().points.size()), per_sample = points / std::max(1u, sim.fluid_count());
        std::printf("probe passes: ");
        for (const auto& x : p.probe_passes) std::printf(" %s", x.c_str());
        std::printf("\n           about %.3g samples per step at the first dt; a sample costs about %.3g %% of one "
                    "compute_density (%g points / %u particles), %.3g %% per step on average\n",
                    std::min(1.0, sampled), 100 * per_sample, points, sim.fluid_count(),
                    100 * per_sample * std::min(1.0, sampled));
      }
      std::printf("ok\n");
      return 0;
    } catch (const gpu::OutOfDeviceMemory& e) {
      std::fprintf(stderr, "%s: error: %s\n", a->scene.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  };
  return c;
}

}  // namespace vksph::cli
