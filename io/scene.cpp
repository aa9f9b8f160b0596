// Scene loader: TOML -> validated Scene (docs/DESIGN.md §3.3). One key table drives parsing, range checks,
// the resolved JSON (run.json) and the generated reference (scenes/README.md, see scene_reference.cpp).
#include "io/scene.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "engine/probe_layout.h"
#include "engine/bodies.h"
#include "engine/solver_registry.h"
#include "io/body_mesh.h"
#include "io/scene_keys.h"

namespace vksph::io {
namespace keys {

// ---- small text helpers ---------------------------------------------------------------------

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
           (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + format_number(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + format_number(hi);
  return "";
}

bool Range::contains(double x) const {
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

static std::string lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// Optimal-string-alignment distance: insertions, deletions, substitutions and adjacent swaps cost 1.
static size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

static size_t common_prefix(std::string_view a, std::string_view b) {
  size_t n = 0;
  while (n < a.size() && n < b.size() && a[n] == b[n]) ++n;
  return n;
}

std::string closest(std::string_view given, const std::vector<std::string>& candidates) {
  const std::string g = lower(given);
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max(), best_prefix = 0;
  for (const auto& c : candidates) {
    const std::string lc = lower(c);
    size_t d = edit_distance(g, lc);
    const size_t shorter = std::min(g.size(), lc.size());
    const bool prefix = shorter >= 3 && (lc.rfind(g, 0) == 0 || g.rfind(lc, 0) == 0);
    const size_t limit = std::max<size_t>(1, shorter / 3);
    if (d > limit && !prefix) continue;
    if (prefix && d > limit) d = limit + 1;  // rank real near-misses above prefix matches
    const size_t cp = common_prefix(g, lc);  // ties: the one that starts alike
    if (d < best_d || (d == best_d && cp > best_prefix)) best_d = d, best = c, best_prefix = cp;
  }
  return best;
}

// ---- the key table --------------------------------------------------------------------------

std::string Key::dotted() const { return std::string(section) + "." + std::string(name); }

namespace {

template <class M>
constexpr Type type_of() {
  if constexpr (std::is_same_v<M, double>) return Type::real;
  else if constexpr (std::is_same_v<M, bool>) return Type::boolean;
  else if constexpr (std::is_enum_v<M>) return Type::enumeration;
  else if constexpr (std::is_integral_v<M>) return Type::integer;
  else if constexpr (std::is_same_v<M, Vec3>) return Type::vector;
  else if constexpr (std::is_same_v<M, std::array<bool, 3>>) return Type::bool_vector;
  else if constexpr (std::is_same_v<M, std::string>) return Type::string;
  else if constexpr (std::is_same_v<M, std::array<double, 4>>) return Type::real4;
  else return Type::string_list;
}

struct Info {
  std::string_view unit;
  Range range;
  std::vector<std::string_view> allowed;
  bool required = false;
  std::string_view default_doc;
  std::string_view description;
};

// A key bound to one member of the Scene; A is a captureless lambda (Scene&, index) -> member&.
template <class A>
Key key(std::string_view section, std::string_view name, A, Info info) {
  using M = std::remove_cvref_t<decltype(A{}(std::declval<Scene&>(), size_t{0}))>;
  Key k;
  k.section = section;
  k.name = name;
  k.type = type_of<M>();
  k.unit = info.unit;
  k.range = info.range;
  k.allowed = std::move(info.allowed);
  k.required = info.required;
  k.default_doc = info.default_doc;
  k.description = info.description;
  k.set = [](Scene& s, size_t i, const Value& v) {
    auto& m = A{}(s, i);
    if constexpr (std::is_same_v<M, double>) m = v.d;
    else if constexpr (std::is_same_v<M, bool>) m = v.b;
    else if constexpr (std::is_enum_v<M> || std::is_integral_v<M>) m = static_cast<M>(v.i);
    else if constexpr (std::is_same_v<M, Vec3>) m = v.v;
    else if constexpr (std::is_same_v<M, std::array<bool, 3>>) m = v.bv;
    else if constexpr (std::is_same_v<M, std::string>) m = v.s;
    else if constexpr (std::is_same_v<M, std::array<double, 4>>) m = v.r4;
    else m = v.list;
  };
  k.get = [](const Scene& s, size_t i) {
    Value v;
    const auto& m = A{}(const_cast<Scene&>(s), i);
    if constexpr (std::is_same_v<M, double>) v.d = m;
    else if constexpr (std::is_same_v<M, bool>) v.b = m;
    else if constexpr (std::is_enum_v<M> || std::is_integral_v<M>) v.i = static_cast<int64_t>(m);
    else if constexpr (std::is_same_v<M, Vec3>) v.v = m;
    else if constexpr (std::is_same_v<M, std::array<bool, 3>>) v.bv = m;
    else if constexpr (std::is_same_v<M, std::string>) v.s = m;
    else if constexpr (std::is_same_v<M, std::array<double, 4>>) v.r4 = m;
    else v.list = m;
    return v;
  };
  return k;
}

// A file name key (Type::path): any non-empty text, resolved against the scene file's folder.
template <class A>
Key path_key(std::string_view section, std::string_view name, A a, Info info) {
  Key k = key(section, name, a, std::move(info));
  k.type = Type::path;
  return k;
}

// simulation.solver: the registry's names and, for the reference, each row's paper and summary.
std::vector<std::string_view> solver_names() {
  std::vector<std::string_view> v;
  for (const auto& r : solver_registry()) v.push_back(r.name);
  return v;
}

std::string_view solver_descriptions() {
  static const std::string text = [] {
    std::string t;
    for (const auto& r : solver_registry())
      t += std::string(t.empty() ? "" : "; ") + "\"" + r.name + "\" (" + r.paper + "): " + r.summary;
    return t;
  }();
  return text;
}

#define AT(expr) [](Scene & s, size_t i) -> decltype(auto) { (void)i; return (expr); }

const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};
const Range kFraction{0.0, 1.0, false, false};
const Range kAtLeastOne{1.0, kInf, false, false};

// Designated initializers leave the other Info members at their defaults, on purpose.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<Key> build_keys() {
  std::vector<Key> k;
  // [simulation]
  k.push_back(key("simulation", "dimension", AT(s.simulation.dimension),
                  {.allowed = {"2", "3"}, .required = true,
                   .description = "2D or 3D; every vector in the scene has this many components"}));
  k.push_back(key("simulation", "solver", AT(s.simulation.solver),
                  {.allowed = solver_names(), .description = solver_descriptions()}));
  k.push_back(key("simulation", "kernel", AT(s.simulation.kernel),
                  {.allowed = {"cubic_spline", "wendland_c2", "muller2003"},
                   .description = "smoothing kernel: cubic spline (Monaghan 1992), Wendland C2 (Dehnen & Aly "
                                  "2012), or Müller et al. 2003 (poly6 density, spiky pressure, viscosity "
                                  "Laplacian)"}));
  k.push_back(key("simulation", "precision", AT(s.simulation.precision),
                  {.allowed = {"float32", "float64"},
                   .description = "arithmetic on the device and real arrays in the VTU output; float64 needs a "
                                  "device with shaderFloat64 (see `vksph devices`)"}));
  k.push_back(key("simulation", "end_time", AT(s.simulation.end_time),
                  {.unit = "s", .range = kNonNegative, .required = true,
                   .description = "simulated time to run; 0 writes the initial frame only"}));
  k.push_back(key("simulation", "gravity", AT(s.simulation.gravity),
                  {.unit = "m/s²", .default_doc = "[0, -9.81] in 2D, [0, -9.81, 0] in 3D",
                   .description = "body force per unit mass (any direction; it also drives the Poiseuille "
                                  "scene)"}));
  k.push_back(key("simulation", "seed", AT(s.simulation.seed),
                  {.range = kNonNegative,
                   .description = "seeds every random choice (fluid.jitter); same seed, same run"}));
  k.push_back(key("simulation", "grid_sort", AT(s.simulation.grid_sort),
                  {.allowed = {"bitonic", "counting", "radix"},
                   .description = "how the neighbour grid is sorted each step, all with the same result: radix "
                                  "(stable LSD radix sort, any cell occupancy), bitonic (the reference, pads to "
                                  "a power of two), counting (atomic histogram; ranks a cell at its count "
                                  "squared, up to 65 535 particles in one cell on lavapipe)"}));
  k.push_back(key("simulation", "neighbour_lists", AT(s.simulation.neighbour_lists),
                  {.allowed = {"auto", "on", "off"},
                   .description = "per-step neighbour lists: after the grid is built, each fluid particle's "
                                  "neighbours are listed once and the loops that run before the particles move "
                                  "read the list instead of the 3^d grid cells, with the same sums bit for bit; "
                                  "auto: on (3-9 times faster loops on lavapipe, docs/BENCHMARKS.md) unless "
                                  "fluid.support needs more than 256 slots; on: also then (up to 4096); each fluid "
                                  "particle has 4-byte slots for 1.5 times the lattice's neighbours (56 in 3D, 24 in "
                                  "2D at support 2: +232 / +104 bytes per particle); PCISPH's predicted-density "
                                  "loop stays on the grid"}));
  k.back().omit_default = true;  // (added later, same results: existing scenes keep their resolved JSON and hash)
  // [time_step]
  k.push_back(key("time_step", "mode", AT(s.time_step.mode),
                  {.allowed = {"adaptive", "fixed"},
                   .description = "adaptive: each step is the smallest of the CFL, force and viscous limits "
                                  "(and dt); fixed: every step is dt"}));
  k.push_back(key("time_step", "dt", AT(s.time_step.dt),
                  {.unit = "s", .range = kPositive,
                   .description = "the fixed step; in adaptive mode the largest step allowed"}));
  k.push_back(key("time_step", "cfl", AT(s.time_step.cfl),
                  {.range = {0.0, 1.0, true, false},
                   .description = "Courant number of the adaptive step: dt <= cfl h / max|v| and (WCSPH) "
                                  "dt <= cfl h / c, h = half the support radius"}));
  // [fluid]
  k.push_back(key("fluid", "spacing", AT(s.fluid.spacing),
                  {.unit = "m", .range = kPositive, .required = true,
                   .description = "initial particle spacing Δx; a box's lattice starts half a spacing in from "
                                  "its corner (x = min + (i + ½) Δx)"}));
  k.push_back(key("fluid", "support", AT(s.fluid.support),
                  {.unit = "spacings", .range = {1.5, kInf, false, false},
                   .description = "kernel support radius in units of spacing; the neighbour grid cell is one "
                                  "support radius wide"}));
  k.push_back(key("fluid", "rest_density", AT(s.fluid.rest_density),
                  {.unit = "kg/m³", .range = kPositive, .description = "rest density ρ0"}));
  k.push_back(key("fluid", "viscosity", AT(s.fluid.viscosity),
                  {.unit = "m²/s", .range = kNonNegative,
                   .description = "kinematic viscosity ν for the laminar and muller2003 models; with 0 (and no "
                                  "artificial viscosity) no viscosity pass runs"}));
  k.push_back(key("fluid", "viscosity_model", AT(s.fluid.viscosity_model),
                  {.allowed = {"laminar", "artificial", "muller2003"},
                   .description = "laminar (Morris, Fox & Zhu 1997, uses viscosity), artificial (Monaghan 1992, "
                                  "uses artificial_alpha) or muller2003 (viscosity-kernel Laplacian, uses "
                                  "viscosity)"}));
  k.push_back(key("fluid", "artificial_alpha", AT(s.fluid.artificial_alpha),
                  {.range = kNonNegative,
                   .description = "Monaghan's α of the artificial viscosity (viscosity_model = \"artificial\"); "
                                  "typical 0.01 to 0.1"}));
  k.push_back(key("fluid", "artificial_wall_friction", AT(s.fluid.artificial_wall_friction),
                  {.description = "viscosity_model = \"artificial\" with wall particles: true = the walls, obstacles "
                                  "and bodies take part in the artificial viscosity with the fluid's α, as fluid at "
                                  "rest at ρ0 (Akinci et al. 2012, eq. 11: a_i −= ψ_b Π_ib ∇W_ib, ψ_b = ρ0 V_b), so "
                                  "flow along a wall is slowed (a viscous layer ν = α c h / (2(d + 2)) grows from it); "
                                  "false = walls are free-slip under artificial viscosity (the laminar and muller2003 "
                                  "models are always no-slip). Default false: existing results unchanged; on the 2D dam "
                                  "break it brings the front closer to Martin & Moyce (RMS L/40 12.0 % -> 10.3 %), but "
                                  "through a wall viscosity some 70 times water's, not the physical boundary layer "
                                  "(docs/PHYSICS.md)"}));
  k.back().omit_default = true;
  k.push_back(key("fluid", "artificial_pressure", AT(s.fluid.artificial_pressure),
                  {.range = {0.0, 1.0, false, false},
                   .description = "ε of a repulsive core between fluid particles closer than the spacing Δx "
                                  "(WCSPH): Monaghan 2000's artificial pressure R f⁴, f = W(r)/W(Δx), with R = ε "
                                  "|p_EOS(0)| / ρ0² constant and f⁴ − 1 cut at 0, so it conserves energy and does "
                                  "not act on the rest lattice. It keeps particles that the p ≥ 0 clamp leaves "
                                  "without pressure (lone particles, splashes: ρ < ρ0) from passing through one "
                                  "another (Monaghan's value: 0.2); 0 = off, the pass unchanged (docs/PHYSICS.md)"}));
  k.back().omit_default = true;
  k.push_back(key("fluid", "adhesion", AT(s.fluid.adhesion),
                  {.unit = "m⁴/(kg s²)", .range = kNonNegative,
                   .description = "β of the walls' adhesion (Akinci, Akinci & Teschner 2013, eq. 6-7): with wall "
                                  "particles every fluid particle within the support H of a wall, obstacle or body "
                                  "particle b is drawn to it, a_i = −β Σ_b ψ_b A(r) r̂, ψ_b = ρ0 V_b, A(r) = "
                                  "0.007 / H^3.25 (−4r²/H + 6r − 2H)^¼ for H/2 < r ≤ H (2D: / H^2.25), so the "
                                  "fluid wets the walls (with surface tension a drop spreads); added by "
                                  "add_surface_tension, which then runs also without CSF; 0 = off, no pass"}));
  k.back().omit_default = true;
  k.push_back(key("fluid", "surface_tension", AT(s.fluid.surface_tension),
                  {.unit = "N/m", .range = kNonNegative,
                   .description = "surface tension coefficient σ (water: 0.0728), the physical one under "
                                  "surface_tension_model = \"csf\" (the pressure inside a drop is σ/R in 2D, 2σ/R "
                                  "in 3D); 0 = no surface-tension term and no normals pass"}));
  k.push_back(key("fluid", "surface_tension_model", AT(s.fluid.surface_tension_model),
                  {.allowed = {"csf", "becker2007"},
                   .description = "csf: continuum surface force σ κ ∇c (Brackbill, Kothe & Zemach 1992) at the "
                                  "free surface, normals from a colour-gradient pass, κ the divergence of the normal "
                                  "along the surface, divided by the local ∫|∇c| across the surface so that the "
                                  "Laplace jump is σ κ (docs/PHYSICS.md); becker2007: the cohesion term of Becker & Teschner 2007 "
                                  "with κ = σ / (ρ0 h³), not calibrated (a 2D disc of radius 20 Δx holds 3.2 σ/R)"}));
  k.back().omit_default = true;
  k.push_back(key("fluid", "eos", AT(s.fluid.eos),
                  {.allowed = {"tait", "linear"},
                   .description = "equation of state: tait, p = ρ0 c² / 7 ((ρ/ρ0)^7 − 1) (Becker & Teschner "
                                  "2007), or linear, p = c² (ρ − ρ0) (Müller et al. 2003)"}));
  k.push_back(key("fluid", "speed_of_sound", AT(s.fluid.speed_of_sound),
                  {.unit = "m/s", .range = kNonNegative,
                   .description = "numerical speed of sound c; 0 = derive 10 · max(sqrt(2 g H), largest initial "
                                  "speed), H the highest fluid column (an error when both are 0)"}));
  k.push_back(key("fluid", "jitter", AT(s.fluid.jitter),
                  {.unit = "spacings", .range = {0.0, 0.5, false, true},
                   .description = "random displacement of the initial lattice (seeded by simulation.seed)"}));
  k.push_back(key("fluid", "hydrostatic_start", AT(s.fluid.hydrostatic_start),
                  {.description = "start at hydrostatic density: each column of the initial lattice is "
                                  "compressed along gravity to the equation of state's density at its depth "
                                  "below the column's top, so still water starts at rest instead of dropping "
                                  "and ringing (gravity along one axis only: with gravity off the axes it is skipped, with a warning, "
                                  "and the fluid starts at rest density; false = the plain lattice)"}));
  k.push_back(key("fluid", "lattice", AT(s.fluid.lattice),
                  {.allowed = {"auto", "square", "hexagonal"},
                   .description = "the initial lattice of the fluid boxes and of the walls: square (spacing Δx), or "
                                  "hexagonal (2D, the same number density: vertical columns b = 0.93 Δx apart, points "
                                  "a = 1.07 Δx apart in a column, every other column raised by a/2, fitted to the "
                                  "domain and continued into its walls; a box holds the lattice points inside it). "
                                  "PCISPH's and DFSPH's constraint resists compression only, and a column of the "
                                  "square lattice sliding against its neighbours makes room that gravity fills (a "
                                  "tank at rest rings); the hexagonal lattice has the least kernel sum at its number "
                                  "density, so no rearrangement makes room. auto = hexagonal for pcisph and dfsph "
                                  "where the scene allows it (2D, a closed box of wall particles or reflecting walls, "
                                  "fluid boxes only: no periodic axis, open face, obstacle, body, sphere, mesh or "
                                  "Taylor-Green box), square otherwise"}));
  k.back().omit_default = true;  // (added later: existing scenes keep their resolved JSON and hash)
  k.push_back(key("fluid", "shifting", AT(s.fluid.shifting),
                  {.allowed = {"none", "fickian", "transport_velocity"},
                   .description = "particle shifting after each step: fickian moves every particle by dr = −D ∇C, "
                                  "D = A h |v_i| dt (Fickian diffusion of the particle concentration C, Lind et al. "
                                  "2012 with Skillen et al. 2013's D), its velocity corrected to the new place by "
                                  "dv = (dr · ∇) v; at a free surface (div r below the threshold) only the part "
                                  "along the surface is kept; any solver, 2D and 3D. transport_velocity (Adami, Hu "
                                  "& Adams 2013): particles move with ṽ = v + dt a_b, a_b the acceleration of the "
                                  "constant background pressure fluid.background_pressure, and the momentum equation "
                                  "gains div(ρ v ⊗ (ṽ − v)) / ρ; for confined flows only (the fluid fills the domain, "
                                  "wall particles or periodic axes; a free surface is refused), simulation.solver = "
                                  "\"wcsph\" only, 2D and 3D; use the laminar viscosity with it"}));
  k.push_back(key("fluid", "shifting_coefficient", AT(s.fluid.shifting_coefficient),
                  {.range = kPositive,
                   .description = "A of D = A h |v_i| dt (Skillen et al. 2013: 1 to 6, 2 recommended); fluid.shifting "
                                  "= \"fickian\""}));
  k.push_back(key("fluid", "shifting_max", AT(s.fluid.shifting_max),
                  {.unit = "spacings", .range = {0.0, 0.5, true, false},
                   .description = "limiter: |dr| is capped at this many spacings in one step"}));
  k.push_back(key("fluid", "shifting_surface_threshold", AT(s.fluid.shifting_surface_threshold),
                  {.unit = "× dimension", .range = {0.0, 1.0, true, true},
                   .description = "free-surface detection: a particle whose div r = −Σ_j V_j r_ij · ∇W_ij (d inside "
                                  "the fluid, about d/2 on a flat surface) is below this times the dimension shifts only "
                                  "along the surface (Lee et al. 2008's 1.5 in 2D and 2.4 in 3D are 0.75 and 0.8)"}));
  k.push_back(key("fluid", "background_pressure", AT(s.fluid.background_pressure),
                  {.unit = "Pa", .range = kNonNegative,
                   .description = "p_b of fluid.shifting = \"transport_velocity\": a_b = −(p_b / m_i) Σ_j (V_i² + "
                                  "V_j²) ∇W_ij (Adami et al. 2013); 0 = ρ0 c², the paper's p_b = p0 = ρ0 c² / γ "
                                  "with its γ = 1 (whatever fluid.eos is)"}));
  k.back().omit_default = true;
  k.push_back(key("fluid", "density", AT(s.fluid.density),
                  {.allowed = {"summation", "continuity"},
                   .description = "summation: ρ_i = Σ_j m W_ij every step; continuity: ρ evolves by Dρ/Dt = Σ_j m "
                                  "(v_i − v_j) · ∇W_ij (+ the walls, + density_diffusion), starting from the "
                                  "summation at frame 0; simulation.solver = \"wcsph\" only (PCISPH and DFSPH "
                                  "correct the summation density)"}));
  k.push_back(key("fluid", "density_diffusion", AT(s.fluid.density_diffusion),
                  {.allowed = {"none", "molteni", "fourtakas"},
                   .description = "diffusion term of the continuity equation (fluid.density = \"continuity\"): "
                                  "δ h c Σ_j V_j ψ_ij · ∇W_ij with ψ_ij = 2 (ρ_j − ρ_i) r_ji / |r_ji|² (Molteni & "
                                  "Colagrossi 2009, δ-SPH), or with the hydrostatic part of ρ_j − ρ_i subtracted "
                                  "(Fourtakas et al. 2019), so a tank at rest stays at rest"}));
  k.push_back(key("fluid", "density_diffusion_delta", AT(s.fluid.density_diffusion_delta),
                  {.range = {0.0, 1.0, false, false},
                   .description = "δ of the diffusion term (0.1 in both papers)"}));
  // [[fluid.box]]
  k.push_back(key("fluid.box", "min", AT(s.fluid.boxes[i].min),
                  {.unit = "m", .required = true, .description = "lower corner; inside the domain"}));
  k.push_back(key("fluid.box", "max", AT(s.fluid.boxes[i].max),
                  {.unit = "m", .required = true, .description = "upper corner; > min on every axis"}));
  k.push_back(key("fluid.box", "velocity", AT(s.fluid.boxes[i].velocity),
                  {.unit = "m/s", .default_doc = "zero", .description = "uniform initial velocity"}));
  {
    Key vf = key("fluid.box", "velocity_field", AT(s.fluid.boxes[i].taylor_green),
                 {.allowed = {"none", "taylor_green"},
                  .description = "initial velocity field instead of velocity: taylor_green is u = −U cos(2πx/L) "
                                 "sin(2πy/L), v = U sin(2πx/L) cos(2πy/L), U = velocity_amplitude, L = the box's "
                                 "width, x and y from the box's min corner"});
    vf.type = Type::enumeration;
    vf.set = [](Scene& s, size_t i, const Value& v) { s.fluid.boxes[i].taylor_green = v.i == 1; };
    vf.get = [](const Scene& s, size_t i) {
      Value v;
      v.i = s.fluid.boxes[i].taylor_green ? 1 : 0;
      return v;
    };
    k.push_back(std::move(vf));
  }
  k.push_back(key("fluid.box", "velocity_amplitude", AT(s.fluid.boxes[i].velocity_amplitude),
                  {.unit = "m/s", .range = kNonNegative,
                   .description = "U of velocity_field; must be > 0 when a field is set"}));
  // [[fluid.sphere]]
  k.push_back(key("fluid.sphere", "center", AT(s.fluid.spheres[i].center),
                  {.unit = "m", .required = true, .description = "centre (a disc in 2D)"}));
  k.push_back(key("fluid.sphere", "radius", AT(s.fluid.spheres[i].radius),
                  {.unit = "m", .range = kPositive, .required = true,
                   .description = "radius; the sphere lies inside the domain"}));
  k.push_back(key("fluid.sphere", "velocity", AT(s.fluid.spheres[i].velocity),
                  {.unit = "m/s", .default_doc = "zero", .description = "uniform initial velocity"}));
  // [pcisph]
  k.push_back(key("pcisph", "max_density_error", AT(s.pcisph.max_density_error),
                  {.unit = "fraction of ρ0", .range = {0.0, 1.0, true, true},
                   .description = "η: iterate until the density error is below it"}));
  k.push_back(key("pcisph", "error", AT(s.pcisph.error),
                  {.allowed = {"max", "mean"},
                   .description = "which density error is compared with η: the largest or the mean over "
                                  "particles"}));
  k.push_back(key("pcisph", "min_iterations", AT(s.pcisph.min_iterations),
                  {.range = kAtLeastOne, .description = "iterations always done (Solenthaler & Pajarola use 3)"}));
  k.push_back(key("pcisph", "max_iterations", AT(s.pcisph.max_iterations),
                  {.range = kAtLeastOne,
                   .description = "iterations at most; a step that ends above η counts as failed; >= "
                                  "min_iterations"}));
  k.push_back(key("pcisph", "wall_constraint", AT(s.pcisph.wall_constraint),
                  {.description = "wall particles take a pressure of their own from their predicted density, as frozen "
                                  "fluid particles, so the wall pushes back when fluid approaches it (issue #16); "
                                  "false leaves Akinci et al. 2012's single wall term alone"}));
  k.push_back(key("pcisph", "max_failed_steps", AT(s.pcisph.max_failed_steps),
                  {.range = kAtLeastOne,
                   .description = "consecutive failed steps before the guard stops the run"}));
  // [dfsph] (defaults as SPlisHSPlasH's scenes)
  k.push_back(key("dfsph", "max_density_error", AT(s.dfsph.max_density_error),
                  {.range = kPositive,
                   .description = "η of the constant-density solver: the mean predicted compression "
                                  "max(ρ*/ρ0 − 1, 0) it iterates down to, as a fraction of ρ0"}));
  k.push_back(key("dfsph", "max_divergence_error", AT(s.dfsph.max_divergence_error),
                  {.range = kPositive,
                   .description = "η of the divergence-free solver: the mean of max(Dρ/Dt, 0) · dt (the density "
                                  "change one step would make), as a fraction of ρ0"}));
  k.push_back(key("dfsph", "min_iterations", AT(s.dfsph.min_iterations),
                  {.range = kAtLeastOne,
                   .description = "iterations the constant-density solver always does (Bender & Koschier use 2); "
                                  "the divergence-free solver does at least one"}));
  k.push_back(key("dfsph", "max_iterations", AT(s.dfsph.max_iterations),
                  {.range = kAtLeastOne,
                   .description = "iterations at most, for each solver; a step whose constant-density solver ends "
                                  "above η counts as failed; >= min_iterations"}));
  k.push_back(key("dfsph", "divergence_solver", AT(s.dfsph.divergence_solver),
                  {.description = "run the divergence-free solver after the positions move (Bender & Koschier "
                                  "2015); false leaves only the constant-density solver"}));
  k.push_back(key("dfsph", "warm_start", AT(s.dfsph.warm_start),
                  {.description = "start both solvers from the last step's κ (Bender & Koschier 2017); false "
                                  "starts them from 0"}));
  k.push_back(key("dfsph", "wall_constraint", AT(s.dfsph.wall_constraint),
                  {.description = "wall particles solve a density constraint of their own in both solvers, as frozen "
                                  "fluid particles, so the wall pushes back when fluid approaches it (issue #16); "
                                  "false leaves Akinci et al. 2012's single wall term alone"}));
  k.push_back(key("dfsph", "max_failed_steps", AT(s.dfsph.max_failed_steps),
                  {.range = kAtLeastOne,
                   .description = "consecutive failed steps before the guard stops the run"}));
  // [guard]
  k.push_back(key("guard", "max_density_error", AT(s.guard.max_density_error),
                  {.unit = "fraction of ρ0", .range = kPositive,
                   .description = "the run stops (status failed) when the largest density error exceeds it"}));
  k.push_back(key("guard", "max_lost_fraction", AT(s.guard.max_lost_fraction),
                  {.unit = "fraction", .range = kFraction,
                   .description = "the run stops when more than this fraction of the particles left the "
                                  "domain"}));
  // [[obstacle.box]]
  k.push_back(key("obstacle.box", "min", AT(s.obstacles[i].min),
                  {.unit = "m", .required = true, .description = "lower corner; inside the domain"}));
  k.push_back(key("obstacle.box", "max", AT(s.obstacles[i].max),
                  {.unit = "m", .required = true, .description = "upper corner; > min on every axis"}));
  // [[fluid.mesh]]
  k.push_back(path_key("fluid.mesh", "file", AT(s.fluid.meshes[i].file),
                       {.required = true,
                        .description = "a closed surface (STL, OBJ, PLY or VTP, read by VTK), relative to the scene "
                                       "file; the fluid fills the domain lattice inside it (3D)"}));
  k.push_back(key("fluid.mesh", "scale", AT(s.fluid.meshes[i].scale),
                  {.range = kPositive, .description = "uniform scale of the mesh's coordinates, applied first"}));
  k.push_back(key("fluid.mesh", "rotate", AT(s.fluid.meshes[i].rotate),
                  {.unit = "-, -, -, deg",
                   .description = "axis (3 numbers, not all 0) and angle in degrees, about the origin, after scale"}));
  k.push_back(key("fluid.mesh", "translate", AT(s.fluid.meshes[i].translate),
                  {.unit = "m", .default_doc = "zero", .description = "offset, applied last"}));
  k.push_back(key("fluid.mesh", "velocity", AT(s.fluid.meshes[i].velocity),
                  {.unit = "m/s", .default_doc = "zero", .description = "uniform initial velocity"}));
  // [[body]]
  k.push_back(key("body", "name", AT(s.bodies[i].name),
                  {.required = true,
                   .description = "unique; names the body in bodies.csv and `vksph check` (the boundary output's "
                                  "`body` array numbers bodies 1, 2, ... in scene order, walls and obstacles 0)"}));
  k.push_back(key("body", "shape", AT(s.bodies[i].shape),
                  {.allowed = {"box", "sphere", "mesh"},
                   .description = "box (min, max), sphere (center, radius; a disc in 2D) or mesh (file, 3D; "
                                  "placed by scale, rotate, translate)"}));
  k.push_back(key("body", "min", AT(s.bodies[i].min), {.unit = "m", .default_doc = "box: required",
                                                       .description = "box: lower corner"}));
  k.push_back(key("body", "max", AT(s.bodies[i].max), {.unit = "m", .default_doc = "box: required",
                                                       .description = "box: upper corner, > min on every axis"}));
  k.push_back(key("body", "center", AT(s.bodies[i].center),
                  {.unit = "m", .default_doc = "sphere, rotate: required",
                   .description = "sphere: centre; rotate and table: the centre of rotation (a sphere's own centre "
                                  "when not given)"}));
  k.push_back(key("body", "radius", AT(s.bodies[i].radius),
                  {.unit = "m", .range = kNonNegative, .default_doc = "sphere: required",
                   .description = "sphere: radius"}));
  k.push_back(path_key("body", "file", AT(s.bodies[i].file),
                       {.default_doc = "mesh: required",
                        .description = "mesh: a closed surface (STL, OBJ, PLY or VTP, read by VTK); table motion of a "
                                       "box or sphere: the CSV; relative to the scene file"}));
  k.push_back(key("body", "scale", AT(s.bodies[i].scale),
                  {.range = kPositive, .description = "mesh: uniform scale, applied first"}));
  k.push_back(key("body", "rotate", AT(s.bodies[i].rotate),
                  {.unit = "-, -, -, deg",
                   .description = "mesh: axis (3 numbers, not all 0) and angle in degrees about the origin, after "
                                  "scale"}));
  k.push_back(key("body", "translate", AT(s.bodies[i].translate),
                  {.unit = "m", .default_doc = "zero", .description = "mesh: offset, applied last"}));
  k.push_back(key("body", "layers", AT(s.bodies[i].layers),
                  {.unit = "spacings", .range = kNonNegative,
                   .description = "boundary particles fill the lattice inside the surface to this depth; 0 = "
                                  "as the walls, ceil(fluid.support) (enough for the kernel)"}));
  k.push_back(key("body", "motion", AT(s.bodies[i].motion),
                  {.allowed = {"static", "oscillate", "rotate", "piston", "flap", "table"},
                   .description = "static; oscillate: d = amplitude · direction · sin(2π τ / period + phase); "
                                  "rotate: about center (and axis in 3D) at angular_velocity; piston and flap: "
                                  "wave makers whose stroke S comes from the first-order Biesel transfer function "
                                  "for wave_height, period and depth (piston H/S = 2(cosh 2kh − 1)/(sinh 2kh + "
                                  "2kh), flap H/S = 4 sinh kh (kh sinh kh − cosh kh + 1)/(kh (sinh 2kh + 2kh)), "
                                  "Dean & Dalrymple 1991, k from ω² = g k tanh kh), d = S/2 sin(ω τ) (flap: the "
                                  "stroke at the still water level, depth above the hinge); table: displacement "
                                  "(and angle) from file, linear in between, held after the last row; τ = t − "
                                  "start. Each motion takes only its own keys. A moving body's particles move rigidly on the "
                                  "device and their velocity enters the wall terms of every solver; the run writes "
                                  "boundary.pvd (one VTU per frame)"}));
  k.push_back(key("body", "start", AT(s.bodies[i].start),
                  {.unit = "s", .range = kNonNegative,
                   .description = "the motion begins (the body rests until then; a ramp starts here)"}));
  k.push_back(key("body", "direction", AT(s.bodies[i].direction),
                  {.default_doc = "[1, 0(, 0)]",
                   .description = "oscillate, piston: direction of the displacement (normalised)"}));
  k.push_back(key("body", "amplitude", AT(s.bodies[i].amplitude),
                  {.unit = "m", .range = kNonNegative, .description = "oscillate: amplitude (required)"}));
  k.push_back(key("body", "period", AT(s.bodies[i].period),
                  {.unit = "s", .range = kNonNegative,
                   .description = "oscillate, piston, flap: period (required, > 0)"}));
  k.push_back(key("body", "phase", AT(s.bodies[i].phase),
                  {.unit = "rad", .description = "oscillate: phase"}));
  k.push_back(key("body", "ramp", AT(s.bodies[i].ramp),
                  {.unit = "periods", .range = kNonNegative,
                   .description = "oscillate, piston, flap: the amplitude grows as (1 − cos(π τ / (ramp · "
                                  "period))) / 2 over this many periods; 0 = none"}));
  k.push_back(key("body", "axis", AT(s.bodies[i].axis),
                  {.default_doc = "[0, 0, 1]",
                   .description = "rotate, flap, table (3D only): axis of rotation; 2D rotations are about z"}));
  k.push_back(key("body", "angular_velocity", AT(s.bodies[i].angular_velocity),
                  {.unit = "rad/s", .description = "rotate: counter-clockwise about axis (required)"}));
  k.push_back(key("body", "wave_height", AT(s.bodies[i].wave_height),
                  {.unit = "m", .range = kNonNegative, .description = "piston, flap: target wave height H (required)"}));
  k.push_back(key("body", "depth", AT(s.bodies[i].depth),
                  {.unit = "m", .range = kNonNegative,
                   .description = "piston, flap: still water depth h in front of the paddle (required)"}));
  k.push_back(key("body", "hinge", AT(s.bodies[i].hinge),
                  {.unit = "m", .default_doc = "flap: required",
                   .description = "flap: the point the flap turns about (on the floor for the transfer function)"}));
  // [domain]
  k.push_back(key("domain", "min", AT(s.domain.min),
                  {.unit = "m", .required = true,
                   .description = "lower corner of the region the fluid may occupy; walls lie outside its "
                                  "faces"}));
  k.push_back(key("domain", "max", AT(s.domain.max),
                  {.unit = "m", .required = true, .description = "upper corner; > min on every axis"}));
  k.push_back(key("domain", "boundary", AT(s.domain.boundary),
                  {.allowed = {"particles", "reflect"},
                   .description = "walls: particles (boundary particles, Akinci et al. 2012) or reflect (clamp "
                                  "to the face and reflect the normal velocity, no wall particles)"}));
  k.push_back(key("domain", "restitution", AT(s.domain.restitution),
                  {.range = kFraction, .description = "fraction of the normal velocity kept on reflection"}));
  k.push_back(key("domain", "periodic", AT(s.domain.periodic),
                  {.default_doc = "all false",
                   .description = "per axis; a periodic axis has no walls and its length must be a whole "
                                  "number >= 3 of grid cells (support · spacing), checked by the engine"}));
  k.push_back(key("domain", "open", AT(s.domain.open),
                  {.allowed = {"-x", "+x", "-y", "+y", "-z", "+z"}, .default_doc = "none",
                   .description = "faces without walls: fluid that crosses one leaves the run as outflow (frozen "
                                  "where it crossed, active = 0, counted in log.csv's outflow column and not by "
                                  "guard.max_lost_fraction); not on a periodic axis"}));
  k.back().omit_default = true;
  // [output]
  k.push_back(key("output", "every", AT(s.output.every),
                  {.unit = "s", .range = kPositive, .description = "simulated time between frames"}));
  {
    Info fields{.description = "extra point arrays to write (id, velocity, density and pressure are always "
                               "written); see Output fields below"};
    for (auto f : kOutputFields) fields.allowed.push_back(f);
    k.push_back(key("output", "fields", AT(s.output.fields), std::move(fields)));
  }
  k.push_back(key("output", "checkpoint_every", AT(s.output.checkpoint_every),
                  {.unit = "s", .range = kPositive,
                   .description = "simulated time between checkpoints; one is also written at the end and on "
                                  "SIGINT/SIGTERM"}));
  k.push_back(key("output", "compression", AT(s.output.compression),
                  {.allowed = {"zlib", "lz4", "none"}, .description = "compression of the VTU data arrays"}));
  k.push_back(key("output", "boundary", AT(s.output.boundary),
                  {.description = "also write the wall and obstacle particles once, to boundary.vtu (with a moving body the "
                                  "boundary is written at every frame, to boundary.pvd, whatever this says)"}));
  // [[probe]]
  k.push_back(key("probe", "name", AT(s.probes[i].name),
                  {.required = true,
                   .description = "column name in probes.csv; unique, no commas, quotes or spaces"}));
  k.push_back(key("probe", "kind", AT(s.probes[i].kind),
                  {.allowed = {"pressure", "velocity", "height", "force"},
                   .description = "pressure: p at position, each fluid particle's pressure carried hydrostatically "
                                  "to the probe, p_j + ρ_j g · (x − x_j), and Shepard-normalised over the fluid "
                                  "alone (weights (m / ρ0) W), so a sensor on a wall or obstacle face (or 0.2–1 spacings from it) reads "
                                  "the wetted side's pressure, not a mix with the empty wall (0 where no fluid is "
                                  "within reach); velocity: the Shepard-normalised speed at position; height: the "
                                  "water level on the line through position along −gravity, measured from the "
                                  "domain's lowest point (the floor when gravity is along an axis), see "
                                  "probe.height; force: the fluid's pressure force on the domain face or obstacle "
                                  "box that position lies on, −∮ p n dA over its wetted faces with p as for "
                                  "pressure (pressure taps every ½ spacing in 2D, 1 spacing in 3D; the force per "
                                  "metre of depth in 2D; viscous shear not included), written as the columns "
                                  "NAME_x, NAME_y (and NAME_z in 3D)"}));
  k.push_back(key("probe", "position", AT(s.probes[i].position),
                  {.unit = "m", .required = true,
                   .description = "sample point, inside the domain and not inside an obstacle box (on its face is "
                                  "allowed); a force probe's point lies on the domain face or on or inside the "
                                  "obstacle box it measures"}));
  k.push_back(key("probe", "every", AT(s.probes[i].every),
                  {.unit = "s", .range = kNonNegative, .default_doc = "0 (output.every)",
                   .description = "simulated time between samples, independent of output.every: probes.csv has one "
                                  "row per sample time t = k · every (k = 0, 1, ...), a probe not sampled at a row's "
                                  "time has nan in its cells. The value at t is interpolated linearly between the "
                                  "two steps around it (exact when a step lands on t, as at frame times); the time "
                                  "steps are not changed by probes. Sampling runs on the device, only on a step that "
                                  "crosses a sample time (the states before and after it)"}));
  k.push_back(key("probe", "height", AT(s.probes[i].height),
                  {.allowed = {"threshold", "integrated"},
                   .description = "kind = height: threshold, the lowest level above which the water fraction φ "
                                  "stays below ½ (spray and droplets above the surface do not count, a continuous "
                                  "sheet does), or integrated, the water depth ∫ φ dz along the line. φ = S_f / "
                                  "(1 − S_w) clamped to [0, 1], S_f = Σ_j (m / ρ0) W the fluid's volume at rest density around the point (a lone droplet fills less than ½ of the kernel) and S_w the same sum "
                                  "over the wall and obstacle particles (the wall-corrected Shepard sum; 0 inside "
                                  "a solid); sampled every ¼ spacing along the line"}));
  return k;
}
#pragma GCC diagnostic pop

#undef AT

template <class V>
void resize_to(V& v, size_t n) {
  v.resize(n);
}

}  // namespace

const std::vector<Key>& all_keys() {
  static const std::vector<Key> k = build_keys();
  return k;
}

const std::vector<Section>& all_sections() {
  static const std::vector<Section> s = {
      {"simulation", false, "What is simulated and how", nullptr, nullptr},
      {"time_step", false, "The time step", nullptr, nullptr},
      {"fluid", false, "Fluid properties and the initial particle lattice", nullptr, nullptr},
      {"fluid.box", true, "Fluid boxes: any number, and with the spheres at least one fluid shape",
       [](const Scene& sc) { return sc.fluid.boxes.size(); },
       [](Scene& sc, size_t n) { resize_to(sc.fluid.boxes, n); }},
      {"fluid.sphere", true, "Fluid spheres (discs in 2D)", [](const Scene& sc) { return sc.fluid.spheres.size(); },
       [](Scene& sc, size_t n) { resize_to(sc.fluid.spheres, n); }},
      {"fluid.mesh", true, "Fluid filling the inside of a closed mesh (3D)",
       [](const Scene& sc) { return sc.fluid.meshes.size(); }, [](Scene& sc, size_t n) { resize_to(sc.fluid.meshes, n); },
       true},
      {"pcisph", false, "PCISPH iteration (validated always, used only when simulation.solver = \"pcisph\")",
       nullptr, nullptr},
      {"dfsph", false, "DFSPH's two solvers (validated always, used only when simulation.solver = \"dfsph\")",
       nullptr, nullptr},
      {"guard", false, "When a run is stopped as unstable", nullptr, nullptr},
      {"obstacle", false, "", nullptr, nullptr},
      {"obstacle.box", true, "Static solid boxes inside the domain, handled like the walls",
       [](const Scene& sc) { return sc.obstacles.size(); }, [](Scene& sc, size_t n) { resize_to(sc.obstacles, n); }},
      {"body", true, "Solids made of boundary particles (Akinci et al. 2012), static or with a prescribed motion",
       [](const Scene& sc) { return sc.bodies.size(); }, [](Scene& sc, size_t n) { resize_to(sc.bodies, n); }, true},
      {"domain", false, "The region the fluid may occupy, and its walls", nullptr, nullptr},
      {"output", false, "Frames and checkpoints", nullptr, nullptr},
      {"probe", true, "Probes (instruments), sampled on the device into probes.csv (column t, then one column per probe, three for a force)",
       [](const Scene& sc) { return sc.probes.size(); }, [](Scene& sc, size_t n) { resize_to(sc.probes, n); }},
  };
  return s;
}

const Section* find_section(std::string_view path) {
  for (const auto& s : all_sections())
    if (s.path == path) return &s;
  return nullptr;
}

const Key* find_key(std::string_view section, std::string_view name) {
  for (const auto& k : all_keys())
    if (k.section == section && k.name == name) return &k;
  return nullptr;
}

}  // namespace keys

namespace keys {
nlohmann::ordered_json value_json(const Key& k, const Value& v, int dim);
}

namespace {

using keys::Key;
using keys::Section;
using keys::Type;
using keys::Value;
using keys::format_number;

constexpr const char* kAxis[3] = {"x", "y", "z"};
const std::string kSetPrefix = "--set ";

std::string node_kind(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// "a string ("abc")": the kind, and the value itself for scalars.
std::string node_desc(const toml::node& n) {
  std::string d = node_kind(n);
  if (n.is_value()) {
    std::string t;
    if (auto* f = n.as_floating_point()) {
      t = format_number(f->get());
    } else {
      std::ostringstream o;
      n.visit([&](const auto& v) { o << v; });
      t = o.str();
    }
    if (t.size() > 40) t = t.substr(0, 40) + "...";
    d += " (" + t + ")";
  }
  return d;
}

std::string quoted_list(const std::vector<std::string_view>& v, std::string_view sep = ", ") {
  std::string r;
  for (size_t i = 0; i < v.size(); ++i) r += (i ? std::string(sep) : "") + "\"" + std::string(v[i]) + "\"";
  return r;
}

std::vector<std::string> to_strings(const std::vector<std::string_view>& v) {
  return std::vector<std::string>(v.begin(), v.end());
}

std::string index_name(std::string_view section, const Section& sec, size_t i) {
  return sec.array ? std::string(section) + "[" + std::to_string(i) + "]" : std::string(section);
}

// Every dotted key, for whole-path "did you mean".
std::vector<std::string> all_dotted() {
  std::vector<std::string> r;
  for (const auto& k : keys::all_keys()) r.push_back(k.dotted());
  return r;
}

std::string toml_escape(std::string_view s) {
  std::string r;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      r += '\\';
      r += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      r += buf;
    } else {
      r += c;
    }
  }
  return r;
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

struct Entry {
  toml::source_region key_source;
  const toml::node* node = nullptr;
};

struct Instance {
  const toml::table* table = nullptr;
  std::map<std::string, Entry, std::less<>> values;
};

class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}

  void apply_override(toml::table& root, const std::string& set);
  Scene load(const toml::table& root);

  [[noreturn]] void fail(const toml::source_region& r, const std::string& msg) const {
    throw SceneError(where(r) + ": error: " + msg);
  }

 private:
  std::string where(const toml::source_region& r) const {
    if (r.path && r.path->rfind(kSetPrefix, 0) == 0) return *r.path;
    if (r.begin.line == 0) return source_ + ":1:1";
    return source_ + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
  }

  void walk(const toml::table& t, const std::string& path, const std::string& display, Instance* inst);
  std::string unknown_key(const std::string& path, const std::string& display, std::string_view leaf) const;
  Value convert(const Key& k, const toml::node& n, const std::string& name) const;
  double number(const toml::node& n, const std::string& name) const;
  void cross_checks(const Scene& s) const;
  void no_fluid_check(const Scene& s) const;
  void transport_velocity_check(const Scene& s) const;
  void body_checks(Scene& s) const;

  const Instance& instance(std::string_view section, size_t i) const { return inst_.find(section)->second[i]; }
  // Where a value is (its node), else its table, else the file.
  toml::source_region region(std::string_view section, size_t i, std::string_view name) const {
    const Instance& in = instance(section, i);
    auto it = in.values.find(name);
    if (it != in.values.end()) return it->second.node->source();
    return in.table ? in.table->source() : toml::source_region{};
  }
  bool given(std::string_view section, size_t i, std::string_view name) const {
    return instance(section, i).values.count(name) != 0;
  }

  std::string source_;
  int dim_ = 3;
  std::map<std::string, std::vector<Instance>, std::less<>> inst_;
};

std::string Loader::unknown_key(const std::string& path, const std::string& display, std::string_view leaf) const {
  std::string full = display.empty() ? std::string(leaf) : display + "." + std::string(leaf);
  // Names in the same table first.
  std::vector<std::string> local;
  for (const auto& k : keys::all_keys())
    if (k.section == path) local.emplace_back(k.name);
  for (const auto& s : keys::all_sections()) {
    std::string_view p = s.path;
    auto dot = p.rfind('.');
    std::string_view parent = dot == std::string_view::npos ? std::string_view{} : p.substr(0, dot);
    if (parent == path) local.emplace_back(dot == std::string_view::npos ? p : p.substr(dot + 1));
  }
  std::string hint = keys::closest(leaf, local);
  if (!hint.empty()) hint = display.empty() ? hint : display + "." + hint;
  if (!hint.empty()) return "unknown key " + full + " (did you mean " + hint + "?)";
  // A key of an array-of-tables child whose [[header]] is missing.
  for (const auto& k : keys::all_keys()) {
    const Section* sec = keys::find_section(k.section);
    if (k.name == leaf && sec->array && !path.empty() && k.section.rfind(path + ".", 0) == 0 &&
        k.section.find('.', path.size() + 1) == std::string_view::npos)
      return "unknown key " + full + " (did you mean " + std::string(k.section) + "[0]." + std::string(leaf) +
             ", under a [[" + std::string(k.section) + "]] header?)";
  }
  if (hint.empty()) {
    // The same name in another table (a key put in the wrong section).
    for (const auto& k : keys::all_keys())
      if (k.name == leaf && !keys::find_section(k.section)->array) {
        hint = k.dotted();
        break;
      }
  }
  if (hint.empty()) hint = keys::closest(path.empty() ? std::string(leaf) : path + "." + std::string(leaf), all_dotted());
  std::string msg = "unknown key " + full;
  if (!hint.empty()) return msg + " (did you mean " + hint + "?)";
  if (local.empty()) return msg + ", expected one of the tables in scenes/README.md";
  std::string list;
  for (size_t i = 0; i < local.size(); ++i) list += (i ? ", " : "") + local[i];
  return msg + ", expected one of: " + list;
}

void Loader::walk(const toml::table& t, const std::string& path, const std::string& display, Instance* inst) {
  // toml::table is ordered by key; report problems in file order.
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (auto&& [k, n] : t) entries.emplace_back(&k, &n);
  auto pos = [](const toml::source_region& r) { return std::pair(r.begin.line, r.begin.column); };
  std::stable_sort(entries.begin(), entries.end(),
                   [&](const auto& a, const auto& b) { return pos(a.first->source()) < pos(b.first->source()); });
  for (const auto& [kp, np] : entries) {
    const toml::key& k = *kp;
    const toml::node& n = *np;
    const std::string leaf(k.str());
    const std::string child = path.empty() ? leaf : path + "." + leaf;
    const std::string child_display = display.empty() ? leaf : display + "." + leaf;
    if (const Section* sec = keys::find_section(child)) {
      if (sec->array) {
        const toml::array* arr = n.as_array();
        if (!arr || (!arr->empty() && !arr->is_array_of_tables()))
          fail(n.source(), child_display + " must be an array of tables ([[" + child + "]]), got " + node_kind(n));
        auto& v = inst_[child];
        for (size_t j = 0; j < arr->size(); ++j) {
          v.push_back(Instance{(*arr)[j].as_table(), {}});
          walk(*(*arr)[j].as_table(), child, child_display + "[" + std::to_string(j) + "]", &inst_[child].back());
        }
      } else {
        const toml::table* tbl = n.as_table();
        if (!tbl) fail(n.source(), child_display + " must be a table ([" + child + "]), got " + node_desc(n));
        Instance& in = inst_[child].front();
        in.table = tbl;
        walk(*tbl, child, child_display, &in);
      }
    } else if (inst && keys::find_key(path, leaf)) {
      inst->values[leaf] = Entry{k.source(), &n};
    } else {
      fail(k.source(), unknown_key(path, display, leaf));
    }
  }
}

double Loader::number(const toml::node& n, const std::string& name) const {
  double x;
  if (auto* i = n.as_integer()) x = static_cast<double>(i->get());
  else if (auto* f = n.as_floating_point()) x = f->get();
  else fail(n.source(), name + " must be a number, got " + node_desc(n));
  if (!std::isfinite(x)) fail(n.source(), name + " must be a finite number (got " + format_number(x) + ")");
  return x;
}

Value Loader::convert(const Key& k, const toml::node& n, const std::string& name) const {
  Value v;
  auto check_range = [&](double x) {
    if (!k.range.contains(x)) fail(n.source(), name + " must be " + k.range.text() + " (got " + format_number(x) + ")");
  };
  auto fixed_length = [&](const toml::array& a, std::string_view what) {
    if (static_cast<int>(a.size()) != dim_)
      fail(n.source(), name + " must have " + std::to_string(dim_) + " " + std::string(what) + " in a " +
                           std::to_string(dim_) + "D scene (got " + std::to_string(a.size()) + ")");
  };
  switch (k.type) {
    case Type::integer: {
      auto* i = n.as_integer();
      if (!i) fail(n.source(), name + " must be an integer, got " + node_desc(n));
      v.i = i->get();
      if (!k.allowed.empty()) {
        std::string got = std::to_string(v.i);
        if (std::find(k.allowed.begin(), k.allowed.end(), got) == k.allowed.end()) {
          std::string list;
          for (size_t j = 0; j < k.allowed.size(); ++j)
            list += (j ? (j + 1 == k.allowed.size() ? " or " : ", ") : "") + std::string(k.allowed[j]);
          fail(n.source(), name + " must be " + list + " (got " + got + ")");
        }
      }
      check_range(static_cast<double>(v.i));
      break;
    }
    case Type::real:
      v.d = number(n, name);
      check_range(v.d);
      break;
    case Type::boolean: {
      auto* b = n.as_boolean();
      if (!b) fail(n.source(), name + " must be true or false, got " + node_desc(n));
      v.b = b->get();
      break;
    }
    case Type::enumeration: {
      auto* s = n.as_string();
      if (!s)
        fail(n.source(), name + " must be a string, one of " + quoted_list(k.allowed) + ", got " + node_desc(n));
      auto it = std::find(k.allowed.begin(), k.allowed.end(), s->get());
      if (it == k.allowed.end()) {
        std::string msg = name + ": unknown value \"" + s->get() + "\", expected one of " + quoted_list(k.allowed);
        std::string hint = keys::closest(s->get(), to_strings(k.allowed));
        if (!hint.empty()) msg += " (did you mean \"" + hint + "\"?)";
        fail(n.source(), msg);
      }
      v.i = it - k.allowed.begin();
      v.s = s->get();
      break;
    }
    case Type::string: {
      auto* s = n.as_string();
      if (!s) fail(n.source(), name + " must be a string, got " + node_desc(n));
      v.s = s->get();
      if (v.s.empty() || v.s.find_first_of(",\" \t\r\n") != std::string::npos)
        fail(n.source(), name + " must be a non-empty name without commas, quotes or spaces (got \"" + v.s + "\")");
      break;
    }
    case Type::path: {
      auto* s = n.as_string();
      if (!s) fail(n.source(), name + " must be a file name (a string), got " + node_desc(n));
      if (s->get().empty()) break;  // none (the resolved JSON of a key left out)
      std::filesystem::path p(s->get());
      if (p.is_relative() && source_.find('<') == std::string::npos)
        p = std::filesystem::path(source_).parent_path() / p;
      v.s = std::filesystem::absolute(p).lexically_normal().string();
      break;
    }
    case Type::real4: {
      auto* a = n.as_array();
      if (!a || a->size() != 4)
        fail(n.source(), name + " must be an array of 4 numbers (an axis and an angle in degrees), got " + node_desc(n));
      for (size_t j = 0; j < 4; ++j) v.r4[j] = number((*a)[j], name + "[" + std::to_string(j) + "]");
      break;
    }
    case Type::vector: {
      auto* a = n.as_array();
      if (!a) fail(n.source(), name + " must be an array of " + std::to_string(dim_) + " numbers, got " + node_desc(n));
      fixed_length(*a, "components");
      for (int j = 0; j < dim_; ++j) v.v[j] = number((*a)[j], name + "[" + std::to_string(j) + "]");
      break;
    }
    case Type::bool_vector: {
      auto* a = n.as_array();
      if (!a)
        fail(n.source(), name + " must be an array of " + std::to_string(dim_) + " booleans, got " + node_desc(n));
      fixed_length(*a, "components");
      for (int j = 0; j < dim_; ++j) {
        auto* b = (*a)[j].as_boolean();
        if (!b)
          fail((*a)[j].source(),
               name + "[" + std::to_string(j) + "] must be true or false, got " + node_desc((*a)[j]));
        v.bv[j] = b->get();
      }
      break;
    }
    case Type::string_list: {
      auto* a = n.as_array();
      if (!a) fail(n.source(), name + " must be an array of strings, got " + node_desc(n));
      for (size_t j = 0; j < a->size(); ++j) {
        const toml::node& e = (*a)[j];
        const std::string ename = name + "[" + std::to_string(j) + "]";
        auto* s = e.as_string();
        if (!s) fail(e.source(), ename + " must be a string, got " + node_desc(e));
        if (std::find(k.allowed.begin(), k.allowed.end(), s->get()) == k.allowed.end()) {
          std::string msg = name + ": unknown entry \"" + s->get() + "\", expected one of " + quoted_list(k.allowed);
          std::string hint = keys::closest(s->get(), to_strings(k.allowed));
          if (!hint.empty()) msg += " (did you mean \"" + hint + "\"?)";
          fail(e.source(), msg);
        }
        if (std::find(v.list.begin(), v.list.end(), s->get()) != v.list.end())
          fail(e.source(), name + " lists \"" + s->get() + "\" twice, expected each entry once");
        v.list.push_back(s->get());
      }
      break;
    }
  }
  return v;
}

void Loader::cross_checks(const Scene& s) const {
  const int d = s.simulation.dimension;
  const auto& dom = s.domain;
  double extent = 0;
  for (int a = 0; a < d; ++a) extent = std::max(extent, std::abs(dom.max[a] - dom.min[a]));
  const double eps = 1e-9 * std::max(extent, 1e-300);

  auto ordered = [&](std::string_view section, size_t i, const std::string& name, const Vec3& lo, const Vec3& hi) {
    for (int a = 0; a < d; ++a)
      if (!(lo[a] < hi[a]))
        fail(region(section, i, "max"), name + " is empty or inverted on the " + kAxis[a] + " axis (min " +
                                            format_number(lo[a]) + ", max " + format_number(hi[a]) +
                                            "), expected min < max on every axis");
  };
  // Derived bounds (sphere extents) print without rounding noise.
  auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", x);
    return std::string(buf);
  };
  // r_lo / r_hi: where the lower / upper bound came from.
  auto inside = [&](const toml::source_region& r_lo, const toml::source_region& r_hi, const std::string& what,
                    const Vec3& lo, const Vec3& hi) {
    for (int a = 0; a < d; ++a)
      if (lo[a] < dom.min[a] - eps || hi[a] > dom.max[a] + eps) {
        std::string span;
        if (lo[a] == hi[a]) {
          span = kAxis[a];
          span += " = ";
          span += num(lo[a]);
        } else {
          span = "[";
          span += num(lo[a]);
          span += ", ";
          span += num(hi[a]);
          span += "]";
        }
        fail(lo[a] < dom.min[a] - eps ? r_lo : r_hi,
             what + " reaches outside the domain on the " + kAxis[a] + " axis (" + span + " is not inside [" +
                 num(dom.min[a]) + ", " + num(dom.max[a]) + "]), expected it inside domain.min..domain.max");
      }
  };
  ordered("domain", 0, "the domain", dom.min, dom.max);

  if (s.fluid.boxes.empty() && s.fluid.spheres.empty() && s.fluid.meshes.empty())
    fail(instance("fluid", 0).table ? instance("fluid", 0).table->source() : toml::source_region{},
         "the scene has no fluid, expected at least one [[fluid.box]], [[fluid.sphere]] or [[fluid.mesh]]");

  bool any_speed = false;
  for (size_t i = 0; i < s.fluid.boxes.size(); ++i) {
    const auto& b = s.fluid.boxes[i];
    const std::string name = "fluid.box[" + std::to_string(i) + "]";
    ordered("fluid.box", i, name, b.min, b.max);
    inside(region("fluid.box", i, "min"), region("fluid.box", i, "max"), name, b.min, b.max);
    double speed = 0;
    for (double c : b.velocity) speed += c * c;
    if (b.taylor_green) {
      if (!(b.velocity_amplitude > 0))
        fail(region("fluid.box", i, "velocity_field"),
             name + ".velocity_field = \"taylor_green\" needs velocity_amplitude > 0 (got " +
                 format_number(b.velocity_amplitude) + ")");
      if (speed > 0)
        fail(region("fluid.box", i, "velocity"),
             name + " has both velocity and velocity_field, expected one of the two");
    } else if (b.velocity_amplitude != 0) {
      fail(region("fluid.box", i, "velocity_amplitude"),
           name + ".velocity_amplitude has no effect, expected velocity_field = \"taylor_green\" with it");
    }
    any_speed = any_speed || speed > 0 || b.taylor_green;
  }
  for (size_t i = 0; i < s.fluid.spheres.size(); ++i) {
    const auto& sp = s.fluid.spheres[i];
    Vec3 lo{}, hi{};
    for (int a = 0; a < d; ++a) lo[a] = sp.center[a] - sp.radius, hi[a] = sp.center[a] + sp.radius;
    inside(region("fluid.sphere", i, "center"), region("fluid.sphere", i, "center"), "fluid.sphere[" + std::to_string(i) + "]", lo, hi);
    for (double c : sp.velocity) any_speed = any_speed || c != 0;
  }
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    const std::string name = "obstacle.box[" + std::to_string(i) + "]";
    ordered("obstacle.box", i, name, o.min, o.max);
    inside(region("obstacle.box", i, "min"), region("obstacle.box", i, "max"), name, o.min, o.max);
  }

  no_fluid_check(s);

  double g2 = 0;
  for (double c : s.simulation.gravity) g2 += c * c;
  if (s.fluid.speed_of_sound == 0 && g2 == 0 && !any_speed)
    fail(region("fluid", 0, "speed_of_sound"),
         "fluid.speed_of_sound is 0 and cannot be derived (gravity and every initial velocity are 0), expected "
         "fluid.speed_of_sound > 0");

  if (s.fluid.density == DensityMode::continuity && std::string_view(solver_row(s.simulation.solver).name) != "wcsph")
    fail(region("fluid", 0, "density"),
         std::string("fluid.density = \"continuity\" works with simulation.solver = \"wcsph\" only, not \"") +
             solver_row(s.simulation.solver).name + "\" (its pressure solver corrects the summation density)");
  if (s.fluid.lattice == Lattice::hexagonal) {
    if (const char* why = hexagonal_lattice_unsupported(s))
      fail(region("fluid", 0, "lattice"), std::string("fluid.lattice = \"hexagonal\" cannot be used here: ") + why +
                                              ", expected fluid.lattice = \"square\" or \"auto\"");
    if (solver_row(s.simulation.solver).traits.compressed_start)
      fail(region("fluid", 0, "lattice"),
           std::string("fluid.lattice = \"hexagonal\" works with simulation.solver = \"pcisph\" or \"dfsph\", not \"") +
               solver_row(s.simulation.solver).name + "\" (its walls' rest fluid is the square lattice's)");
  }
  if (s.fluid.shifting == Shifting::transport_velocity) transport_velocity_check(s);
  if (given("fluid", 0, "background_pressure") && s.fluid.shifting != Shifting::transport_velocity)
    fail(region("fluid", 0, "background_pressure"),
         "fluid.background_pressure has no effect without fluid.shifting = \"transport_velocity\", expected "
         "fluid.shifting = \"transport_velocity\" with it");
  if (s.fluid.density_diffusion != DensityDiffusion::none && s.fluid.density != DensityMode::continuity)
    fail(region("fluid", 0, "density_diffusion"),
         "fluid.density_diffusion has no effect with fluid.density = \"summation\", expected fluid.density = "
         "\"continuity\" with it");

  if (s.fluid.adhesion > 0 && s.domain.boundary != BoundaryMode::particles)
    fail(region("fluid", 0, "adhesion"),
         "fluid.adhesion pulls the fluid towards wall particles and has no effect with domain.boundary = "
         "\"reflect\", expected domain.boundary = \"particles\" with it");

  if (s.dfsph.min_iterations > s.dfsph.max_iterations)
    fail(region("dfsph", 0, given("dfsph", 0, "min_iterations") ? "min_iterations" : "max_iterations"),
         "dfsph.min_iterations (" + std::to_string(s.dfsph.min_iterations) + ") is above dfsph.max_iterations (" +
             std::to_string(s.dfsph.max_iterations) + "), expected min_iterations <= max_iterations");

  if (s.pcisph.min_iterations > s.pcisph.max_iterations)
    fail(region("pcisph", 0, given("pcisph", 0, "min_iterations") ? "min_iterations" : "max_iterations"),
         "pcisph.min_iterations (" + std::to_string(s.pcisph.min_iterations) + ") is above pcisph.max_iterations (" +
             std::to_string(s.pcisph.max_iterations) + "), expected min_iterations <= max_iterations");

  for (size_t i = 0; i < s.probes.size(); ++i) {
    const auto& p = s.probes[i];
    const std::string name = "probe[" + std::to_string(i) + "]";
    for (size_t j = 0; j < i; ++j)
      if (s.probes[j].name == p.name)
        fail(region("probe", i, "name"), name + ".name \"" + p.name + "\" is already used by probe[" +
                                             std::to_string(j) + "], expected unique probe names");
    inside(region("probe", i, "position"), region("probe", i, "position"), name + ".position", p.position,
           p.position);
    if (p.kind == ProbeKind::height && g2 == 0)
      fail(region("probe", i, "kind"), name + ".kind = \"height\" needs a nonzero simulation.gravity");
    if (p.kind == ProbeKind::force) {
      std::string why;
      if (!force_target(s, p, &why)) fail(region("probe", i, "position"), name + ".position " + why);
    } else if (int o = obstacle_holding(s, p.position); o >= 0) {
      fail(region("probe", i, "position"),
           name + ".position is inside obstacle.box[" + std::to_string(o) + "], a solid, expected a point in the "
               "fluid domain or on the box's face (a wall sensor sits on the face or 0.2-1 spacings in front of it)");
    }
    if (p.height != HeightDefinition::threshold && p.kind != ProbeKind::height)
      fail(region("probe", i, "height"), name + ".height applies to kind = \"height\" only");
  }
}


// [[body]] and [[fluid.mesh]]: each shape's and motion's own keys and no other, the files they name
// (meshes through VTK, table motions), inside the domain, no two bodies sharing a lattice point.
void Loader::body_checks(Scene& s) const {
  const int d = s.simulation.dimension;
  auto mesh_of = [&](std::string_view section, size_t i, const std::string& file, double scale,
                     const std::array<double, 4>& rot, const Vec3& tr) {
    if (d != 3) fail(region(section, i, "file"), index_name(section, *keys::find_section(section), i) +
                                                     " is a mesh, expected simulation.dimension = 3 for meshes");
    if (rot[0] == 0 && rot[1] == 0 && rot[2] == 0)
      fail(region(section, i, "rotate"), std::string(section) + "[" + std::to_string(i) +
                                             "].rotate has the axis [0, 0, 0], expected a nonzero axis and an angle");
    try {
      return load_solid_surface(file, scale, rot, tr);
    } catch (const MeshFileError& e) {
      fail(region(section, i, "file"), std::string(section) + "[" + std::to_string(i) + "].file: " + e.what());
    }
  };
  for (size_t i = 0; i < s.fluid.meshes.size(); ++i) {
    auto& fm = s.fluid.meshes[i];
    fm.surface = mesh_of("fluid.mesh", i, fm.file, fm.scale, fm.rotate, fm.translate);
  }
  if (!s.bodies.empty() && s.domain.boundary != BoundaryMode::particles)
    fail(region("body", 0, "name"), "[[body]] needs domain.boundary = \"particles\" (bodies are boundary particles), "
                                    "got \"reflect\"");
  // which keys each shape and motion takes (name, shape, layers, motion apply to every body)
  struct Uses {
    std::string_view key;
    bool (*applies)(const Body&);
  };
  static const std::vector<Uses> uses = {
      {"min", [](const Body& b) { return b.shape == BodyShape::box; }},
      {"max", [](const Body& b) { return b.shape == BodyShape::box; }},
      {"radius", [](const Body& b) { return b.shape == BodyShape::sphere; }},
      {"center", [](const Body& b) { return b.shape == BodyShape::sphere || b.motion == Motion::rotate || b.motion == Motion::table; }},
      {"file", [](const Body& b) { return b.shape == BodyShape::mesh || b.motion == Motion::table; }},
      {"scale", [](const Body& b) { return b.shape == BodyShape::mesh; }},
      {"rotate", [](const Body& b) { return b.shape == BodyShape::mesh; }},
      {"translate", [](const Body& b) { return b.shape == BodyShape::mesh; }},
      {"start", [](const Body& b) { return b.moves(); }},
      {"direction", [](const Body& b) { return b.motion == Motion::oscillate || b.motion == Motion::piston; }},
      {"amplitude", [](const Body& b) { return b.motion == Motion::oscillate; }},
      {"phase", [](const Body& b) { return b.motion == Motion::oscillate; }},
      {"period", [](const Body& b) { return b.motion == Motion::oscillate || b.motion == Motion::piston || b.motion == Motion::flap; }},
      {"ramp", [](const Body& b) { return b.motion == Motion::oscillate || b.motion == Motion::piston || b.motion == Motion::flap; }},
      {"axis", [](const Body& b) { return b.motion == Motion::rotate || b.motion == Motion::flap || b.motion == Motion::table; }},
      {"angular_velocity", [](const Body& b) { return b.motion == Motion::rotate; }},
      {"wave_height", [](const Body& b) { return b.motion == Motion::piston || b.motion == Motion::flap; }},
      {"depth", [](const Body& b) { return b.motion == Motion::piston || b.motion == Motion::flap; }},
      {"hinge", [](const Body& b) { return b.motion == Motion::flap; }},
  };
  double g = 0;
  for (double c : s.simulation.gravity) g += c * c;
  g = std::sqrt(g);
  for (size_t i = 0; i < s.bodies.size(); ++i) {
    Body& b = s.bodies[i];
    const std::string name = "body[" + std::to_string(i) + "]";
    const std::string shape = std::string("shape = \"") + shape_name(b.shape) + "\"";
    const std::string motion = std::string("motion = \"") + motion_name(b.motion) + "\"";
    for (size_t j = 0; j < i; ++j)
      if (s.bodies[j].name == b.name)
        fail(region("body", i, "name"), name + ".name \"" + b.name + "\" is already used by body[" + std::to_string(j) +
                                            "], expected unique body names");
    // given with a value of its own (the resolved JSON of run.json lists every key at its default)
    auto set_here = [&](std::string_view key) {
      if (!given("body", i, key)) return false;
      static Scene defaults = [] {
        Scene d;
        d.bodies.resize(1);
        return d;
      }();
      const Key* k = keys::find_key("body", key);
      return keys::value_json(*k, k->get(s, i), d) != keys::value_json(*k, k->get(defaults, 0), d);
    };
    for (const auto& u : uses)
      if (set_here(u.key) && !u.applies(b))
        fail(region("body", i, u.key), name + "." + std::string(u.key) + " does not apply to a body with " + shape +
                                           " and " + motion + ", expected only its shape's and its motion's keys");
    if (set_here("axis") && d == 2)
      fail(region("body", i, "axis"), name + ".axis is for 3D scenes; 2D rotations are about z");
    auto require = [&](std::string_view key, const std::string& why) {
      if (!given("body", i, key))
        fail(instance("body", i).table ? instance("body", i).table->source() : toml::source_region{},
             name + "." + std::string(key) + " is missing, expected it for " + why);
    };
    auto positive = [&](std::string_view key, double v) {
      if (!(v > 0)) fail(region("body", i, key), name + "." + std::string(key) + " must be > 0 for " + motion +
                                                     " (got " + format_number(v) + ")");
    };
    switch (b.shape) {
      case BodyShape::box:
        require("min", shape);
        require("max", shape);
        for (int a = 0; a < d; ++a)
          if (!(b.min[a] < b.max[a]))
            fail(region("body", i, "max"), name + " is empty or inverted on the " + kAxis[a] + " axis (min " +
                                               format_number(b.min[a]) + ", max " + format_number(b.max[a]) +
                                               "), expected min < max on every axis");
        break;
      case BodyShape::sphere:
        require("center", shape);
        require("radius", shape);
        positive("radius", b.radius);
        break;
      case BodyShape::mesh:
        require("file", shape);
        b.surface = mesh_of("body", i, b.file, b.scale, b.rotate, b.translate);
        break;
    }
    switch (b.motion) {
      case Motion::fixed: break;
      case Motion::oscillate:
        require("amplitude", motion);
        require("period", motion);
        positive("period", b.period);
        break;
      case Motion::rotate:
        if (b.shape != BodyShape::sphere) require("center", motion);
        require("angular_velocity", motion);
        break;
      case Motion::piston:
      case Motion::flap:
        require("wave_height", motion);
        require("period", motion);
        require("depth", motion);
        positive("period", b.period);
        positive("depth", b.depth);
        if (b.motion == Motion::flap) require("hinge", motion);
        if (!(g > 0)) fail(region("body", i, "motion"), name + "." + motion + " needs gravity for the dispersion relation");
        break;
      case Motion::table: {
        if (b.shape == BodyShape::mesh)
          fail(region("body", i, "motion"), name + " is a mesh with " + motion +
                                                ": its file names the mesh, so a table motion is for box and sphere "
                                                "bodies");
        require("file", motion);
        if (b.shape != BodyShape::sphere) require("center", motion);
        b.table = load_motion_table(b.file, d);
        break;
      }
    }
    if (d == 3 && (b.motion == Motion::rotate || b.motion == Motion::flap || b.motion == Motion::table) &&
        b.axis[0] == 0 && b.axis[1] == 0 && b.axis[2] == 0)
      fail(region("body", i, "axis"), name + ".axis is [0, 0, 0], expected a nonzero axis");
    if ((b.motion == Motion::oscillate || b.motion == Motion::piston) && b.direction[0] == 0 && b.direction[1] == 0 &&
        b.direction[2] == 0)
      fail(region("body", i, "direction"), name + ".direction is zero, expected a nonzero direction");
    // inside the domain, at rest
    Vec3 lo, hi;
    body_bounds(b, d, lo, hi);
    double extent = 0;
    for (int a = 0; a < d; ++a) extent = std::max(extent, s.domain.max[a] - s.domain.min[a]);
    const char* at = b.shape == BodyShape::box ? "max" : b.shape == BodyShape::sphere ? "center" : "file";
    for (int a = 0; a < d; ++a)
      if (lo[a] < s.domain.min[a] - 1e-9 * extent || hi[a] > s.domain.max[a] + 1e-9 * extent)
        fail(region("body", i, at), name + " (\"" + b.name + "\") reaches outside the domain on the " + kAxis[a] +
                                        " axis ([" + format_number(lo[a]) + ", " + format_number(hi[a]) +
                                        "] is not inside [" + format_number(s.domain.min[a]) + ", " +
                                        format_number(s.domain.max[a]) + "]), expected it inside domain.min..domain.max");
  }
  // overlap: a point of the domain lattice inside two bodies (over the overlap of their bounds)
  const double dx = s.fluid.spacing;
  for (size_t i = 0; i < s.bodies.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      Vec3 alo, ahi, blo, bhi, lo{0, 0, 0}, hi{0, 0, 0};
      body_bounds(s.bodies[i], d, alo, ahi);
      body_bounds(s.bodies[j], d, blo, bhi);
      bool apart = false;
      for (int a = 0; a < d; ++a) {
        lo[a] = std::max(alo[a], blo[a]), hi[a] = std::min(ahi[a], bhi[a]);
        apart = apart || lo[a] > hi[a];
      }
      if (apart || !(dx > 0)) continue;
      long first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
      double cells = 1;
      for (int a = 0; a < d; ++a) {
        first[a] = static_cast<long>(std::floor((lo[a] - s.domain.min[a]) / dx - 0.5));
        last[a] = static_cast<long>(std::ceil((hi[a] - s.domain.min[a]) / dx - 0.5));
        cells *= double(last[a] - first[a] + 1);
      }
      if (cells > 2e7) continue;  // (a huge overlap of bounds: left to the sampling)
      for (long z = first[2]; z <= last[2]; ++z)
        for (long y = first[1]; y <= last[1]; ++y)
          for (long x = first[0]; x <= last[0]; ++x) {
            long idx[3] = {x, y, z};
            Vec3 p{0, 0, 0};
            for (int a = 0; a < d; ++a) p[a] = s.domain.min[a] + (double(idx[a]) + 0.5) * dx;
            if (body_signed_distance(s.bodies[i], p, d) < 0 && body_signed_distance(s.bodies[j], p, d) < 0)
              fail(region("body", i, "name"), "body[" + std::to_string(i) + "] (\"" + s.bodies[i].name +
                                                  "\") overlaps body[" + std::to_string(j) + "] (\"" + s.bodies[j].name +
                                                  "\"), expected bodies that share no lattice point");
          }
    }
  // open faces: not on a periodic axis
  for (const auto& f : s.domain.open) {
    int a = f[1] - 'x';
    if (a >= d) fail(region("domain", 0, "open"), "domain.open lists \"" + f + "\", a face of a " + std::to_string(d) +
                                                      "D scene has no " + kAxis[a] + " axis");
    if (s.domain.periodic[a])
      fail(region("domain", 0, "open"), "domain.open lists \"" + f + "\" on the periodic " + kAxis[a] +
                                            " axis, expected open faces on walled axes only");
  }
}

// A scene whose shapes hold no lattice point x = min + (i + 1/2) dx (engine/particles.cpp) makes no fluid
// particles: bad input, blamed on fluid.spacing (obstacles covering the fluid are the model's check).
// fluid.shifting = "transport_velocity" is for confined flows (Adami et al. 2013): WCSPH, wall
// particles or periodic axes, no open face, and fluid everywhere in the domain outside the obstacles
// (a lattice of cell centres one spacing apart, each inside a fluid box or sphere): a free surface is
// refused, as the background pressure would pull the surface particles apart.
void Loader::transport_velocity_check(const Scene& s) const {
  const auto where = region("fluid", 0, "shifting");
  const std::string what = "fluid.shifting = \"transport_velocity\"";
  if (std::string_view(solver_row(s.simulation.solver).name) != "wcsph")
    fail(where, what + " works with simulation.solver = \"wcsph\" only, not \"" +
                    solver_row(s.simulation.solver).name + "\" (its velocity and positions are the solver's own)");
  const int d = s.simulation.dimension;
  const auto& dom = s.domain;
  for (int a = 0; a < d; ++a)
    if (!dom.periodic[a] && dom.boundary != BoundaryMode::particles)
      fail(where, what + " needs wall particles (domain.boundary = \"particles\") or a periodic " +
                      std::string(1, "xyz"[a]) + " axis: at a reflecting face the background pressure is one-sided");
  if (dom.open_mask())
    fail(where, what + " is for confined flows: domain.open lets fluid out through a free surface");
  if (!s.fluid.meshes.empty())
    fail(where, what + " is for confined flows: a fluid.mesh does not fill the domain");
  const double dx = s.fluid.spacing;
  long n[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) n[a] = std::max(1L, static_cast<long>(std::floor((dom.max[a] - dom.min[a]) / dx + 1e-6)));
  const double tol = 1e-9 * dx;
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) {
        const long c[3] = {i, j, k};
        Vec3 x{};
        for (int a = 0; a < d; ++a) x[a] = dom.min[a] + (c[a] + 0.5) * (dom.max[a] - dom.min[a]) / n[a];
        auto in_box = [&](const Vec3& lo, const Vec3& hi) {
          for (int a = 0; a < d; ++a)
            if (x[a] < lo[a] - tol || x[a] > hi[a] + tol) return false;
          return true;
        };
        bool solid = false, fluid = false;
        for (const auto& o : s.obstacles) solid = solid || in_box(o.min, o.max);
        for (const auto& b : s.fluid.boxes) fluid = fluid || in_box(b.min, b.max);
        for (const auto& sp : s.fluid.spheres) {
          double r2 = 0;
          for (int a = 0; a < d; ++a) r2 += (x[a] - sp.center[a]) * (x[a] - sp.center[a]);
          fluid = fluid || r2 <= sp.radius * sp.radius;
        }
        if (solid || fluid) continue;
        std::string at;
        for (int a = 0; a < d; ++a) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.4g", a ? ", " : "", x[a]);
          at += buf;
        }
        fail(where, what + " is for confined flows, but the fluid leaves (" + at +
                        ") empty: a free surface; fill the domain with fluid or use fluid.shifting = \"fickian\"");
      }
}

void Loader::no_fluid_check(const Scene& s) const {
  const int d = s.simulation.dimension;
  const double dx = s.fluid.spacing;
  auto count = [&](double len) { return static_cast<long>(std::floor(len / dx + 1e-6)); };
  if (!s.fluid.meshes.empty()) return;  // (a mesh's lattice is counted by the model)
  std::string why;  // the first shape's reason
  for (size_t i = 0; i < s.fluid.boxes.size(); ++i) {
    const auto& b = s.fluid.boxes[i];
    int thin = -1;
    for (int a = 0; a < d && thin < 0; ++a)
      if (count(b.max[a] - b.min[a]) < 1) thin = a;
    if (thin < 0) return;
    if (why.empty())
      why = "fluid.box[" + std::to_string(i) + "] is " + format_number(b.max[thin] - b.min[thin]) + " m wide on the " +
            kAxis[thin] + " axis, less than one spacing, expected fluid.spacing <= " +
            format_number(b.max[thin] - b.min[thin]) + " m";
  }
  for (size_t i = 0; i < s.fluid.spheres.size(); ++i) {
    const auto& sp = s.fluid.spheres[i];
    // the domain lattice point nearest the centre (per axis), give or take round-off
    long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    bool empty_lattice = false;
    for (int a = 0; a < d; ++a) {
      long n = count(s.domain.max[a] - s.domain.min[a]);
      long c = std::lround((sp.center[a] - s.domain.min[a]) / dx - 0.5);
      lo[a] = std::clamp(c - 1, 0L, n - 1), hi[a] = std::clamp(c + 1, 0L, n - 1);
      empty_lattice = empty_lattice || n < 1;
    }
    for (long k = lo[2]; k <= hi[2] && !empty_lattice; ++k)
      for (long j = lo[1]; j <= hi[1]; ++j)
        for (long m = lo[0]; m <= hi[0]; ++m) {
          long idx[3] = {m, j, k};
          double r2 = 0;
          for (int a = 0; a < d; ++a) {
            double x = s.domain.min[a] + (double(idx[a]) + 0.5) * dx - sp.center[a];
            r2 += x * x;
          }
          if (r2 < sp.radius * sp.radius) return;
        }
    if (why.empty())
      why = "fluid.sphere[" + std::to_string(i) + "] (radius " + format_number(sp.radius) +
            " m) holds no lattice point domain.min + (i + 1/2) spacing, expected a fluid.spacing well below " +
            format_number(2 * sp.radius) + " m";
  }
  fail(region("fluid", 0, "spacing"), "fluid.spacing = " + format_number(dx) + " m makes no fluid particles: " + why +
                                          (s.fluid.boxes.size() + s.fluid.spheres.size() > 1
                                               ? " (and no other fluid shape holds a particle either)"
                                               : ""));
}

Scene Loader::load(const toml::table& root) {
  inst_.clear();
  for (const auto& sec : keys::all_sections()) {
    auto& v = inst_[std::string(sec.path)];
    if (!sec.array) v.push_back(Instance{});
  }
  walk(root, "", "", nullptr);

  Scene s;
  s.source = source_;
  for (const auto& sec : keys::all_sections())
    if (sec.array) sec.resize(s, inst_[std::string(sec.path)].size());

  for (const Key& k : keys::all_keys()) {
    const Section& sec = *keys::find_section(k.section);
    const auto& instances = inst_[std::string(k.section)];
    for (size_t i = 0; i < instances.size(); ++i) {
      const Instance& in = instances[i];
      const std::string name = index_name(k.section, sec, i) + "." + std::string(k.name);
      auto it = in.values.find(k.name);
      if (it == in.values.end()) {
        if (k.required) {
          std::string expected = k.type == Type::vector ? "an array of " + std::to_string(dim_) + " numbers"
                                 : k.type == Type::integer && !k.allowed.empty() ? "2 or 3"
                                 : k.type == Type::string ? "a name"
                                                          : "a number";
          if (!k.unit.empty()) expected += " [" + std::string(k.unit) + "]";
          fail(in.table ? in.table->source() : toml::source_region{},
               name + " is missing, expected " + expected + " (a required key)");
        }
        continue;
      }
      Value v = convert(k, *it->second.node, name);
      k.set(s, i, v);
      if (k.section == "simulation" && k.name == "dimension") dim_ = static_cast<int>(v.i);
    }
  }
  // z is 0 in 2D scenes (vectors were read with two components; gravity's default has z = 0 already).
  body_checks(s);
  cross_checks(s);

  s.resolved_json = keys::resolved_json(s);
  s.hash = keys::fnv1a_hex(s.resolved_json);
  return s;
}

void Loader::apply_override(toml::table& root, const std::string& set) {
  const std::string label = kSetPrefix + set;
  auto bad = [&](const std::string& msg) -> SceneError { return SceneError(label + ": error: " + msg); };
  const size_t eq = set.find('=');
  if (eq == std::string::npos) throw bad("expected KEY=VALUE, e.g. --set fluid.spacing=0.005");
  const std::string path = trim(std::string_view(set).substr(0, eq));
  const std::string value_text = trim(std::string_view(set).substr(eq + 1));

  // Path segments: name or name[index].
  struct Segment {
    std::string name;
    long index = -1;
  };
  std::vector<Segment> segs;
  {
    size_t p = 0;
    while (true) {
      size_t dot = path.find('.', p);
      std::string part = path.substr(p, dot == std::string::npos ? std::string::npos : dot - p);
      Segment sg;
      auto br = part.find('[');
      sg.name = part.substr(0, br);
      bool ok = !sg.name.empty() && std::all_of(sg.name.begin(), sg.name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
      });
      if (br != std::string::npos) {
        std::string idx = part.substr(br + 1);
        ok = ok && idx.size() >= 2 && idx.back() == ']' &&
             std::all_of(idx.begin(), idx.end() - 1, [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
        if (ok) sg.index = std::stol(idx.substr(0, idx.size() - 1));
      }
      if (!ok) throw bad("malformed key \"" + path + "\", expected a dotted key such as fluid.spacing or fluid.box[0].max");
      segs.push_back(sg);
      if (dot == std::string::npos) break;
      p = dot + 1;
    }
  }

  // Validate the path against the key table before touching the scene.
  std::string norm;
  auto unknown = [&](const std::string& shown, const std::string& normalised) {
    std::string hint = keys::closest(normalised, all_dotted());
    std::vector<std::string> secs;
    for (const auto& s : keys::all_sections()) secs.emplace_back(s.path);
    if (hint.empty()) hint = keys::closest(normalised, secs);
    return bad("unknown key " + shown + (hint.empty() ? ", expected a key listed in scenes/README.md"
                                                        : " (did you mean " + hint + "?)"));
  };
  std::string norm_all;
  for (size_t i = 0; i < segs.size(); ++i) {
    if (i) norm_all += '.';
    norm_all += segs[i].name;
  }
  for (size_t i = 0; i + 1 < segs.size(); ++i) {
    if (i) norm += '.';
    norm += segs[i].name;
    const Section* sec = keys::find_section(norm);
    if (!sec) throw unknown(path, norm_all);
    if (sec->array && segs[i].index < 0)
      throw bad(norm + " is an array of tables, expected an index such as " + norm + "[0]");
    if (!sec->array && segs[i].index >= 0) throw bad(norm + " is a table, not an array, expected no index");
  }
  const Segment& last = segs.back();
  const std::string full = norm.empty() ? last.name : norm + "." + last.name;
  const Section* whole = keys::find_section(full);
  if (keys::find_key(norm, last.name)) {
    if (last.index >= 0) throw bad(full + " takes no index");
  } else if (!(whole && whole->array && last.index >= 0)) {
    throw unknown(path, norm_all);
  }

  // The value: TOML if it parses, else a bare string. Its nodes carry the --set as their source.
  toml::table vt;
  bool parsed = false;
  try {
    vt = toml::parse("v = " + value_text, label);
    parsed = vt.size() == 1 && vt.contains("v");
  } catch (const toml::parse_error&) {
    parsed = false;
  }
  if (!parsed) vt = toml::parse("v = \"" + toml_escape(value_text) + "\"", label);
  toml::node* value = vt.get("v");

  // Walk to the containing table, creating what is missing; indexed arrays may grow by one.
  toml::table* t = &root;
  std::string at;
  auto step = [&](const Segment& sg, bool leaf_is_element) -> toml::table* {
    if (!at.empty()) at += '.';
    at += sg.name;
    if (sg.index < 0) {
      toml::node* n = t->get(sg.name);
      if (!n) n = &t->insert_or_assign(sg.name, toml::table{}).first->second;
      if (!n->is_table()) throw bad(at + " is " + node_kind(*n) + " in the scene, expected a table");
      return n->as_table();
    }
    toml::node* n = t->get(sg.name);
    if (!n) n = &t->insert_or_assign(sg.name, toml::array{}).first->second;
    toml::array* arr = n->as_array();
    if (!arr) throw bad(at + " is " + node_kind(*n) + " in the scene, expected an array of tables");
    const size_t idx = static_cast<size_t>(sg.index);
    if (idx > arr->size())
      throw bad(at + " has " + std::to_string(arr->size()) + " entries, index " + std::to_string(idx) +
                " is out of range (expected at most " + std::to_string(arr->size()) + ", which appends one)");
    if (leaf_is_element) return nullptr;
    if (idx == arr->size()) arr->push_back(toml::table{});
    toml::table* e = (*arr)[idx].as_table();
    if (!e) throw bad(at + "[" + std::to_string(idx) + "] is " + node_kind((*arr)[idx]) + ", expected a table");
    return e;
  };
  for (size_t i = 0; i + 1 < segs.size(); ++i) t = step(segs[i], false);
  if (last.index >= 0) {
    // A whole array element: --set 'fluid.box[1]={min=[...], max=[...]}'.
    if (!value->is_table()) throw bad(full + "[" + std::to_string(last.index) + "] must be a table, got " + node_kind(*value));
    step(last, true);
    toml::array* arr = t->get(last.name)->as_array();
    const size_t idx = static_cast<size_t>(last.index);
    if (idx == arr->size()) arr->push_back(std::move(*value->as_table()));
    else arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(idx), std::move(*value->as_table()));
    return;
  }
  value->visit([&](auto& v) { t->insert_or_assign(last.name, std::move(v)); });
}

toml::table parse_toml(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& r = e.source();
    std::string where = source_name + ":" + std::to_string(std::max<uint32_t>(1, r.begin.line)) + ":" +
                        std::to_string(std::max<uint32_t>(1, r.begin.column));
    std::string d(e.description());
    std::replace(d.begin(), d.end(), '\n', ' ');
    throw SceneError(where + ": error: invalid TOML: " + d);
  }
}

toml::table load_root(std::string_view text, const std::string& source_name, Loader& loader,
                      const std::vector<std::string>& overrides) {
  toml::table root = parse_toml(text, source_name);
  for (const auto& o : overrides) loader.apply_override(root, o);
  return root;
}

void json_to_toml(const nlohmann::json& j, toml::table& out, const std::string& source_name);

std::unique_ptr<toml::node> json_node(const nlohmann::json& j, const std::string& source_name) {
  if (j.is_object()) {
    auto t = std::make_unique<toml::table>();
    json_to_toml(j, *t, source_name);
    return t;
  }
  if (j.is_array()) {
    auto a = std::make_unique<toml::array>();
    for (const auto& e : j) {
      auto n = json_node(e, source_name);
      n->visit([&](auto& v) { a->push_back(std::move(v)); });
    }
    return a;
  }
  if (j.is_boolean()) return std::make_unique<toml::value<bool>>(j.get<bool>());
  if (j.is_number_integer()) return std::make_unique<toml::value<int64_t>>(j.get<int64_t>());
  if (j.is_number_float()) return std::make_unique<toml::value<double>>(j.get<double>());
  if (j.is_string()) return std::make_unique<toml::value<std::string>>(j.get<std::string>());
  throw SceneError(source_name + ":1:1: error: the resolved scene holds a null value, expected numbers, strings, "
                                 "booleans, arrays and objects");
}

void json_to_toml(const nlohmann::json& j, toml::table& out, const std::string& source_name) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    auto n = json_node(it.value(), source_name);
    n->visit([&](auto& v) { out.insert_or_assign(it.key(), std::move(v)); });
  }
}

}  // namespace

namespace keys {

nlohmann::ordered_json value_json(const Key& k, const Value& v, int dim) {
  switch (k.type) {
    case Type::integer: return v.i;
    case Type::real: return v.d;
    case Type::boolean: return v.b;
    case Type::enumeration: return std::string(k.allowed[static_cast<size_t>(v.i)]);
    case Type::string: return v.s;
    case Type::path: return v.s;
    case Type::real4: return {v.r4[0], v.r4[1], v.r4[2], v.r4[3]};
    case Type::vector: {
      auto a = nlohmann::ordered_json::array();
      for (int i = 0; i < dim; ++i) a.push_back(v.v[i]);
      return a;
    }
    case Type::bool_vector: {
      auto a = nlohmann::ordered_json::array();
      for (int i = 0; i < dim; ++i) a.push_back(static_cast<bool>(v.bv[i]));
      return a;
    }
    case Type::string_list: {
      auto a = nlohmann::ordered_json::array();
      for (const auto& e : v.list) a.push_back(e);
      return a;
    }
  }
  return {};
}

std::string resolved_json(const Scene& s) {
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  const int dim = s.simulation.dimension;
  for (const auto& sec : all_sections()) {
    nlohmann::ordered_json* parent = &root;
    std::string_view p = sec.path;
    for (auto dot = p.find('.'); dot != std::string_view::npos; dot = p.find('.')) {
      parent = &(*parent)[std::string(p.substr(0, dot))];
      p = p.substr(dot + 1);
    }
    const std::string last(p);
    static const Scene defaults;
    auto fill = [&](nlohmann::ordered_json& obj, size_t i) {
      for (const auto& k : all_keys())
        if (k.section == sec.path) {
          auto v = value_json(k, k.get(s, i), dim);
          if (k.omit_default && !sec.array && v == value_json(k, k.get(defaults, 0), dim)) continue;
          obj[std::string(k.name)] = std::move(v);
        }
    };
    if (sec.array && sec.omit_empty && sec.count(s) == 0) continue;
    if (sec.array) {
      auto arr = nlohmann::ordered_json::array();
      for (size_t i = 0; i < sec.count(s); ++i) {
        auto obj = nlohmann::ordered_json::object();
        fill(obj, i);
        arr.push_back(std::move(obj));
      }
      (*parent)[last] = std::move(arr);
    } else {
      auto& obj = (*parent)[last];
      if (obj.is_null()) obj = nlohmann::ordered_json::object();
      fill(obj, 0);
    }
  }
  return root.dump(2);
}

std::string fnv1a_hex(std::string_view text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace keys

Scene load_scene_text(std::string_view toml, const std::string& source_name,
                      const std::vector<std::string>& overrides) {
  Loader loader(source_name);
  toml::table root = load_root(toml, source_name, loader, overrides);
  return loader.load(root);
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": error: cannot open the scene file, expected a readable TOML file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path + ": error: cannot read the scene file");
  return load_scene_text(text.str(), path, overrides);
}

Scene load_scene_json(std::string_view resolved_json, const std::string& source_name,
                      const std::vector<std::string>& overrides) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(resolved_json);
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(source_name + ":1:1: error: invalid JSON: " + std::string(e.what()));
  }
  if (!j.is_object()) throw SceneError(source_name + ":1:1: error: the resolved scene must be a JSON object");
  toml::table root;
  json_to_toml(j, root, source_name);
  Loader loader(source_name);
  for (const auto& o : overrides) loader.apply_override(root, o);
  return loader.load(root);
}

std::vector<KeyDifference> scene_differences(const Scene& a, const Scene& b) {
  const nlohmann::ordered_json ja = nlohmann::ordered_json::parse(a.resolved_json),
                               jb = nlohmann::ordered_json::parse(b.resolved_json);
  std::vector<KeyDifference> out;
  // Tables recurse; an array of tables recurses per element; anything else is one key's value.
  auto walk = [&](auto& self, const nlohmann::ordered_json& x, const nlohmann::ordered_json& y,
                  const std::string& path) -> void {
    auto is_tables = [](const nlohmann::ordered_json& v) {
      return v.is_array() && !v.empty() && v.front().is_object();
    };
    if (x.is_object() && y.is_object()) {
      for (auto it = x.begin(); it != x.end(); ++it) {
        const std::string p = path.empty() ? it.key() : path + "." + it.key();
        if (y.contains(it.key())) self(self, it.value(), y.at(it.key()), p);
        else out.push_back({p, it.value().dump(), ""});
      }
      for (auto it = y.begin(); it != y.end(); ++it)
        if (!x.contains(it.key())) out.push_back({path.empty() ? it.key() : path + "." + it.key(), "", it.value().dump()});
      return;
    }
    if ((is_tables(x) || is_tables(y)) && x.is_array() && y.is_array()) {
      for (size_t i = 0; i < std::max(x.size(), y.size()); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (i < x.size() && i < y.size()) self(self, x[i], y[i], p);
        else out.push_back({p, i < x.size() ? x[i].dump() : "", i < y.size() ? y[i].dump() : ""});
      }
      return;
    }
    if (x != y) out.push_back({path, x.dump(), y.dump()});
  };
  walk(walk, ja, jb, "");
  return out;
}

}  // namespace vksph::io
