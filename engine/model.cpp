#include "engine/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/bodies.h"
#include "engine/particles.h"
#include "engine/solver_registry.h"

namespace vksph {
namespace {

double norm3(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

[[noreturn]] void fail(const Scene& s, const std::string& what) {
  throw ModelError(s.source + ": error: " + what);
}

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string extent_text(const Vec3& e, int d) {
  std::string t = num(e[0]) + " x " + num(e[1]);
  if (d == 3) t += " x " + num(e[2]);
  return t + " m";
}

// What the lattice changes of the fluid the scene asks for, as warnings: particles left out inside
// obstacles (per shape and obstacle), boxes the spacing does not divide, shapes with no particle.
// A scene left with no fluid particle at all is bad input.
void report_fill(const Scene& s, Model& m) {
  const int d = m.dimension;
  // (a scene past 2^31 particles is refused by the Simulation; this one is not enumerated either)
  double estimate = 0;
  for (const auto& b : s.fluid.boxes) {
    double v = 1;
    for (int a = 0; a < d; ++a) v *= (b.max[a] - b.min[a]) / m.spacing;
    estimate += v;
  }
  for (const auto& sp : s.fluid.spheres) estimate += std::pow(2 * sp.radius / m.spacing + 2, d);
  for (const auto& fm : s.fluid.meshes)
    if (fm.surface) {
      double v = 1;
      for (int a = 0; a < d; ++a) v *= (fm.surface->hi[a] - fm.surface->lo[a]) / m.spacing + 2;
      estimate += v;
    }
  if (estimate >= 1e8) return;  // (counting would take seconds; only a huge scene skips the report)
  const std::string unit = d == 3 ? " m³" : " m²";
  uint64_t total = 0;
  std::vector<std::string> warnings;
  for (const ShapeFill& f : fluid_fill(m)) {
    total += f.particles();
    for (size_t k = 0; k < f.in_obstacle.size(); ++k)
      if (f.in_obstacle[k])
        warnings.push_back(f.name + " overlaps obstacle.box[" + std::to_string(k) + "]: " +
                           std::to_string(f.in_obstacle[k]) + " of its " + std::to_string(f.lattice) +
                           " lattice points lie inside the obstacle and are left out");
    for (size_t k = 0; k < f.in_body.size(); ++k)
      if (f.in_body[k])
        warnings.push_back(f.name + " overlaps body \"" + s.bodies[k].name + "\": " + std::to_string(f.in_body[k]) +
                           " of its " + std::to_string(f.lattice) +
                           " lattice points lie inside the body and are removed");
    if (f.lattice == 0) {
      warnings.push_back(f.name + " gets no particles at fluid.spacing " + num(m.spacing) + " m");
      continue;
    }
    if (!f.box) continue;
    bool short_axis = false;
    double asked = 1, filled = 1;
    for (int a = 0; a < d; ++a) {
      short_axis = short_axis || f.asked_extent[a] - f.filled_extent[a] > 1e-6 * m.spacing;
      asked *= f.asked_extent[a];
      filled *= f.filled_extent[a];
    }
    if (short_axis)
      warnings.push_back(f.name + " (" + extent_text(f.asked_extent, d) + ") is not a whole number of spacings (" +
                         num(m.spacing) + " m): its lattice fills " + extent_text(f.filled_extent, d) +
                         " from its min corner, " + num(filled) + unit + " of the " + num(asked) + unit + " asked (" +
                         num(100 * (1 - filled / asked)) + " % less fluid)");
  }
  if (total == 0)
    fail(s, "fluid.spacing " + num(m.spacing) + " m leaves no fluid particles: every lattice point of the fluid "
            "shapes lies inside an obstacle (" + (warnings.empty() ? std::string("none") : warnings[0]) + ")");
  for (const auto& w : warnings) m.warnings.push_back(s.source + ": warning: " + w);
}

// Each body's boundary particles, sampled once (engine/particles.cpp), and what the lattice makes of
// its shape: a body with no particle, or whose particles (each standing for a cell of one spacing)
// span less than its shape by more than a spacing on an axis, is reported.
void sample_bodies(const Scene& s, Model& m) {
  const int d = m.dimension;
  for (const Body& b : s.bodies) {
    m.body_particles.push_back(sample_body(m, b));
    const auto& pts = m.body_particles.back();
    const std::string name = "body \"" + b.name + "\"";
    if (pts.empty()) {
      m.warnings.push_back(s.source + ": warning: " + name + " gets no boundary particles at fluid.spacing " +
                           num(m.spacing) + " m (it is thinner than the lattice): the fluid passes through it");
      continue;
    }
    Vec3 lo, hi, plo{INFINITY, INFINITY, INFINITY}, phi{-INFINITY, -INFINITY, -INFINITY}, asked{}, filled{};
    body_bounds(b, d, lo, hi);
    for (const auto& p : pts)
      for (int a = 0; a < d; ++a) plo[a] = std::min(plo[a], p[a]), phi[a] = std::max(phi[a], p[a]);
    bool short_axis = false;
    for (int a = 0; a < d; ++a) {
      asked[a] = hi[a] - lo[a];
      filled[a] = phi[a] - plo[a] + m.spacing;
      short_axis = short_axis || asked[a] - filled[a] > m.spacing * (1 + 1e-9);
    }
    if (short_axis)
      m.warnings.push_back(s.source + ": warning: " + name + " (" + extent_text(asked, d) + ") comes out as " +
                           extent_text(filled, d) + " of boundary particles at fluid.spacing " + num(m.spacing) +
                           " m, smaller than its shape by more than a spacing");
  }
}

}  // namespace

const char* name_of(Kernel k) {
  switch (k) {
    case Kernel::cubic_spline: return "cubic_spline";
    case Kernel::wendland_c2: return "wendland_c2";
    case Kernel::muller2003: return "muller2003";
  }
  return "?";
}
const char* name_of(ViscosityModel v) {
  switch (v) {
    case ViscosityModel::laminar: return "laminar";
    case ViscosityModel::artificial: return "artificial";
    case ViscosityModel::muller2003: return "muller2003";
  }
  return "?";
}

std::vector<Vec3> lattice_offsets(const Model& m) {
  std::vector<Vec3> out;
  if (m.hexagonal) {
    const int n = static_cast<int>(std::ceil(m.support / std::min(m.hex_a, m.hex_b))) + 2;
    for (int c = -n; c <= n; ++c)
      for (int k = -n; k <= n; ++k) {
        Vec3 r{c * m.hex_b, (k + 0.5 * (c & 1)) * m.hex_a, 0.0};
        if (norm3(r) < m.support) out.push_back(r);
      }
    return out;
  }
  const int d = m.dimension, n = static_cast<int>(std::ceil(m.support / m.spacing)) + 1;
  for (int z = (d == 3 ? -n : 0); z <= (d == 3 ? n : 0); ++z)
    for (int y = -n; y <= n; ++y)
      for (int x = -n; x <= n; ++x) {
        Vec3 r{x * m.spacing, y * m.spacing, z * m.spacing};
        if (norm3(r) < m.support) out.push_back(r);
      }
  return out;
}

Model make_model(const Scene& s) {
  Model m;
  m.scene = s;
  m.dimension = s.simulation.dimension;
  const int d = m.dimension;
  m.spacing = s.fluid.spacing;
  m.support = s.fluid.support * s.fluid.spacing;
  m.smoothing_length = m.support / 2.0;
  m.kernel = kernel_constants(s.simulation.kernel, d, m.support);
  double sum = lattice_kernel_sum(s.simulation.kernel, m.kernel, d, m.spacing);
  // The hexagonal lattice (fluid.lattice; auto: the solvers that hold rho0 against compression only,
  // PCISPH and DFSPH, where the scene allows it). Their constraint does not resist a column of the
  // square lattice sliding by half a spacing against its neighbours (its kernel sum falls from 1.0009
  // to 0.9975 at support 2, to the hexagonal 0.9971 when the columns also close up), so gravity settles
  // the fluid into that room and a tank at rest rings (docs/PHYSICS.md); the hexagonal arrangement is
  // the one of least kernel sum at a given number density, so no rearrangement makes room.
  m.hexagonal = s.fluid.lattice == Lattice::hexagonal ||
                (s.fluid.lattice == Lattice::automatic && !solver_row(s.simulation.solver).traits.compressed_start &&
                 !hexagonal_lattice_unsupported(s));
  if (m.hexagonal) {
    // equal number density to the square lattice (a b = dx^2, b = a sqrt(3) / 2), fitted to the domain
    const double a0 = m.spacing * std::sqrt(2.0 / std::sqrt(3.0)), b0 = a0 * std::sqrt(3.0) / 2.0;
    const double width = s.domain.max[0] - s.domain.min[0], height = s.domain.max[1] - s.domain.min[1];
    m.hex_columns = std::max(1, static_cast<int>(std::lround(width / b0)));
    m.hex_rows = std::max(1, static_cast<int>(std::lround(height / a0)));
    m.hex_b = width / m.hex_columns;
    m.hex_a = height / m.hex_rows;
    sum = 0.0;
    for (const Vec3& r : lattice_offsets(m)) sum += kernel_w(s.simulation.kernel, m.kernel, norm3(r));
  }
  m.lattice_sum = sum * std::pow(m.spacing, d);
  m.mass = s.fluid.rest_density / sum;
  m.boundary_volume = 1.0 / sum;
  m.boundary_particles = s.domain.boundary == BoundaryMode::particles;

  // Fluid height along gravity and the fastest initial speed, for the derived speed of sound.
  Vec3 up{0, 0, 0};
  double g = norm3(s.simulation.gravity);
  if (g > 0)
    for (int a = 0; a < 3; ++a) up[a] = -s.simulation.gravity[a] / g;
  double lo = INFINITY, hi = -INFINITY, vmax = 0.0;
  auto extend = [&](const Vec3& p) {
    double h = p[0] * up[0] + p[1] * up[1] + p[2] * up[2];
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  };
  for (const auto& b : s.fluid.boxes) {
    for (int c = 0; c < 8; ++c) extend({c & 1 ? b.max[0] : b.min[0], c & 2 ? b.max[1] : b.min[1], c & 4 ? b.max[2] : b.min[2]});
    vmax = std::max({vmax, norm3(b.velocity), b.taylor_green ? b.velocity_amplitude : 0.0});
  }
  for (const auto& sp : s.fluid.spheres) {
    Vec3 a = sp.center, b = sp.center;
    for (int k = 0; k < 3; ++k) a[k] -= sp.radius * up[k], b[k] += sp.radius * up[k];
    extend(a);
    extend(b);
    vmax = std::max(vmax, norm3(sp.velocity));
  }
  for (const auto& fm : s.fluid.meshes)
    if (fm.surface) {
      for (int c = 0; c < 8; ++c)
        extend({c & 1 ? fm.surface->hi[0] : fm.surface->lo[0], c & 2 ? fm.surface->hi[1] : fm.surface->lo[1],
                c & 4 ? fm.surface->hi[2] : fm.surface->lo[2]});
      vmax = std::max(vmax, norm3(fm.velocity));
    }
  m.fluid_height = hi > lo ? hi - lo : 0.0;
  if (s.fluid.speed_of_sound > 0) {
    m.speed_of_sound = s.fluid.speed_of_sound;
    m.speed_of_sound_source = "fluid.speed_of_sound";
  } else {
    double vg = std::sqrt(2.0 * g * m.fluid_height);
    m.speed_of_sound = 10.0 * std::max(vg, vmax);
    if (!(m.speed_of_sound > 0))
      fail(s, "fluid.speed_of_sound must be set (> 0): there is neither gravity nor an initial velocity to derive it from");
    char buf[160];
    if (vg >= vmax)
      std::snprintf(buf, sizeof buf, "derived: 10 sqrt(2 g H), H = %.4g m", m.fluid_height);
    else
      std::snprintf(buf, sizeof buf, "derived: 10 x max initial speed %.4g m/s", vmax);
    m.speed_of_sound_source = buf;
  }
  double c2 = m.speed_of_sound * m.speed_of_sound;
  m.eos_stiffness = s.fluid.eos == Eos::tait ? s.fluid.rest_density * c2 / 7.0 : c2;

  bool all_periodic = true;
  for (int a = 0; a < d; ++a) {
    if (s.domain.periodic[a]) m.periodic_mask |= 1u << a;
    else all_periodic = false;
  }
  m.clamp_pressure = !all_periodic;
  m.wall_layers = m.boundary_particles ? static_cast<int>(std::ceil(s.fluid.support - 1e-9)) : 0;

  // The grid covers the domain and its wall layers; cells are at least one support radius wide.
  m.cell_count = 1;
  for (int a = 0; a < 3; ++a) {
    if (a >= d) {
      m.grid_min[a] = 0.0;
      m.cell_size[a] = 1.0;
      m.grid_dims[a] = 1;
      continue;
    }
    double len = s.domain.max[a] - s.domain.min[a];
    if (s.domain.periodic[a]) {
      auto cells = static_cast<uint32_t>(std::floor(len / m.support * (1 + 1e-12)));
      if (cells < 3)
        fail(s, "domain.periodic: axis " + std::string(1, "xyz"[a]) + " is " + std::to_string(len) +
                    " m long, shorter than 3 grid cells of the support radius " + std::to_string(m.support) + " m");
      m.grid_min[a] = s.domain.min[a];
      m.cell_size[a] = len / cells;
      m.grid_dims[a] = cells;
    } else {
      double pad = m.wall_layers * m.spacing;
      m.grid_min[a] = s.domain.min[a] - pad;
      m.cell_size[a] = m.support;
      double cells = std::floor((len + 2 * pad) / m.support) + 1;  // checked before the 32-bit cast
      if (!(cells < 4.0e9))
        fail(s, "the neighbour grid would need more than 4e9 cells; enlarge fluid.spacing or shrink the domain");
      m.grid_dims[a] = static_cast<uint32_t>(cells);
    }
    if (double(m.cell_count) * m.grid_dims[a] > 4.0e9)
      fail(s, "the neighbour grid would need more than 4e9 cells; enlarge fluid.spacing or shrink the domain");
    m.cell_count *= m.grid_dims[a];
  }

  // float32 positions far from the origin: the spacing between representable values (2^-23 of the
  // largest coordinate's power of two) against the particle spacing
  if (s.simulation.precision == Precision::float32) {
    double far = 0;
    for (int a = 0; a < d; ++a) far = std::max({far, std::abs(s.domain.min[a]), std::abs(s.domain.max[a])});
    double resolution = far > 0 ? std::ldexp(1.0, std::ilogb(far) - 23) : 0.0;
    if (resolution > 0.01 * m.spacing) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "warning: float32 positions at |x| up to %.6g m resolve only %.3g m = %.3g spacings, so densities "
                    "and forces are noisy; simulation.precision = \"float64\" keeps them exact (or move the domain "
                    "near the origin)", far, resolution, resolution / m.spacing);
      m.warnings.push_back(s.source + ": " + buf);
    }
  }

  // Monaghan 2000's core is a term of compute_forces' pressure force, which only WCSPH has
  if (s.fluid.artificial_pressure > 0 && !solver_row(s.simulation.solver).traits.pressure_force)
    fail(s, "fluid.artificial_pressure works with simulation.solver = \"wcsph\" only, not \"" +
                std::string(solver_row(s.simulation.solver).name) + "\"");

  // The hydrostatic start needs gravity along one axis (engine/particles.cpp); say when it is skipped.
  int gravity_axes = 0;
  for (int a = 0; a < d; ++a) gravity_axes += s.simulation.gravity[a] != 0.0;
  if (s.fluid.hydrostatic_start && gravity_axes > 1 && solver_row(s.simulation.solver).traits.compressed_start)
    m.warnings.push_back(s.source + ": warning: simulation.gravity is not along an axis, so fluid.hydrostatic_start "
                         "is skipped: the fluid starts at rest density (zero pressure) and settles under gravity; "
                         "set fluid.hydrostatic_start = false to say so");

  // Wall and obstacle particles, counted before the 32-bit counts of the buffers hold them: the
  // shell of wall_layers around the domain lattice and each obstacle's lattice.
  {
    double inner = 1, outer = 1, obstacles = 0;
    for (int a = 0; a < d; ++a) {
      double n = std::ceil((s.domain.max[a] - s.domain.min[a]) / m.spacing);
      inner *= n;
      outer *= n + (s.domain.periodic[a] ? 0 : 2 * m.wall_layers);
    }
    for (const auto& o : s.obstacles) {
      double v = 1;
      for (int a = 0; a < d; ++a) v *= std::floor((o.max[a] - o.min[a]) / m.spacing) + 1;
      obstacles += v;
    }
    double walls = m.boundary_particles ? outer - inner + obstacles : 0;
    if (m.boundary_particles)
      for (const Body& b : s.bodies) {
        Vec3 lo, hi;
        double v = 1;
        body_bounds(b, d, lo, hi);
        for (int a = 0; a < d; ++a) v *= std::floor((hi[a] - lo[a]) / m.spacing) + 1;
        walls += v;
      }
    if (walls >= 2147483648.0)
      fail(s, "the walls and obstacles would need about " + num(walls) + " boundary particles (fluid.spacing " +
                  num(m.spacing) + " m); vksph handles at most 2147483648; enlarge fluid.spacing");
  }

  sample_bodies(s, m);
  for (const Body& b : s.bodies) m.bodies_move |= m.boundary_particles && b.moves();
  for (const Body& b : s.bodies) m.bodies_turn |= m.boundary_particles && b.turns();
  report_fill(s, m);

  // The step's neighbour lists (issue #20): slots for 1.5 times the lattice points within the support
  // radius (self and the shell at r = H included: a compressed lattice has them inside; walls continue
  // the lattice), rounded up to 8; a particle with more neighbours reads the grid.
  // auto is on: a loop over a list runs its body for every entry, where a lane walking 3^d cells runs it
  // (masked) whenever any lane of its SIMD group has a neighbour, for ~7 candidates per neighbour
  // (docs/BENCHMARKS.md: 3-9x per loop on lavapipe)
  const auto lists = s.simulation.neighbour_lists;
  m.neighbour_lists = lists != NeighbourLists::off;
  if (m.neighbour_lists) {
    const int reach = static_cast<int>(std::ceil(s.fluid.support));
    uint64_t inside = 0;
    for (int z = d == 3 ? -reach : 0; z <= (d == 3 ? reach : 0); ++z)
      for (int y = -reach; y <= reach; ++y)
        for (int x = -reach; x <= reach; ++x)
          inside += double(x * x + y * y + z * z) <= s.fluid.support * s.fluid.support;
    const uint64_t slots = (3 * inside / 2 + 7) / 8 * 8;
    if (slots > 4096 && lists == NeighbourLists::on)
      fail(s, "simulation.neighbour_lists = \"on\": fluid.support " + num(s.fluid.support) + " spacings would need " +
                  std::to_string(slots) + " list slots (4 bytes each) per fluid particle, more than 4096; set it to "
                  "\"auto\" or \"off\"");
    m.neighbour_capacity = static_cast<uint32_t>(slots);
    // auto: a support that wide is a test of the extremes, not a production run; the grid serves it
    if (lists == NeighbourLists::automatic && slots > 256) m.neighbour_lists = false, m.neighbour_capacity = 0;
  }

  const auto& f = s.fluid;
  m.viscosity_pass = f.viscosity_model == ViscosityModel::artificial ? f.artificial_alpha > 0 : f.viscosity > 0;
  return m;
}

}  // namespace vksph
