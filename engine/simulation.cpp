#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <map>

#include "engine/bodies.h"

#include "engine/continuity.h"
#include "engine/kernels.h"
#include "engine/shifting.h"
#include "engine/surface_tension.h"

namespace vksph {

uint64_t Plan::total_bytes() const {
  uint64_t t = 0;
  for (const auto& b : buffers) t += b.bytes;
  return t;
}

double Plan::fluid_bytes_per_particle() const {
  uint64_t t = 0;
  for (const auto& b : buffers)
    if (b.per_particle) t += b.bytes;
  return fluid ? double(t) / fluid : 0.0;
}

const char* bad_pass_name(uint32_t bits) {
  if (bits & gpu::BAD_DENSITY) return "compute_density";
  if (bits & gpu::BAD_FORCES) return "compute_forces";
  if (bits & gpu::BAD_INTEGRATE) return "integrate";
  if (bits & gpu::BAD_PCISPH) return "pcisph_correct_pressure/pcisph_pressure_force";
  if (bits & gpu::BAD_DFSPH) return "dfsph_compute_factor/dfsph_*_error/dfsph_correct_velocity";
  if (bits & gpu::BAD_SHIFT) return "compute_shift/apply_shift/compute_transport_velocity";
  return "none";
}

namespace {

uint32_t real_bytes_of(const Model& m) { return m.scene.simulation.precision == Precision::float64 ? 8 : 4; }

// Refuses a plan the device cannot hold, saying how many fluid particles would fit.
void check_fits(gpu::Context& ctx, const Model& m, const Plan& plan, const std::string& what) {
  try {
    ctx.check_memory(plan.total_bytes(), what);
  } catch (const gpu::OutOfDeviceMemory& e) {
    double per = make_plan(m, 1000, 0, ctx.workgroup_size()).fluid_bytes_per_particle();
    throw gpu::OutOfDeviceMemory(std::string(e.what()) + "; at most about " +
                                 std::to_string(uint64_t(0.9 * ctx.memory_available() / per)) + " particles would fit");
  }
}

// The scene's enums are the contract's constants (shaders/shared/contract.h).
static_assert(uint32_t(Kernel::cubic_spline) == gpu::KERNEL_CUBIC_SPLINE);
static_assert(uint32_t(Kernel::wendland_c2) == gpu::KERNEL_WENDLAND_C2);
static_assert(uint32_t(Kernel::muller2003) == gpu::KERNEL_MULLER2003);

// The scene's specialization constants: what every pass is compiled for.
PassConfig pass_config_of(const Model& m, const SolverTraits& t, const Solver& solver) {
  const Scene& s = m.scene;
  PassConfig cfg;
  cfg.fp64 = real_bytes_of(m) == 8;
  uint32_t viscosity = gpu::VISCOSITY_NONE;
  if (m.viscosity_pass) {
    switch (s.fluid.viscosity_model) {
      case ViscosityModel::laminar: viscosity = gpu::VISCOSITY_LAMINAR; break;
      case ViscosityModel::artificial: viscosity = gpu::VISCOSITY_ARTIFICIAL; break;
      case ViscosityModel::muller2003: viscosity = gpu::VISCOSITY_MULLER2003; break;
    }
  }
  cfg.spec = {{gpu::SPEC_DIMENSION, uint32_t(m.dimension)},
              {gpu::SPEC_KERNEL, uint32_t(s.simulation.kernel)},
              {gpu::SPEC_EOS, s.fluid.eos == Eos::tait ? gpu::EOS_TAIT : gpu::EOS_LINEAR},
              {gpu::SPEC_VISCOSITY, viscosity},
              {gpu::SPEC_BOUNDARY, m.boundary_particles ? gpu::BOUNDARY_PARTICLES : gpu::BOUNDARY_REFLECT},
              {gpu::SPEC_PERIODIC, m.periodic_mask},
              {gpu::SPEC_CLAMP_PRESSURE, m.clamp_pressure ? 1u : 0u},
              {gpu::SPEC_SURFACE_TENSION, surface_tension_mode(m)},
              {gpu::SPEC_EOS_PRESSURE, t.eos_pressure ? 1u : 0u},
              {gpu::SPEC_PRESSURE_FORCE, t.pressure_force ? 1u : 0u},
              {gpu::SPEC_WALL_DENSITY, t.wall_density_own ? gpu::WALL_DENSITY_OWN : gpu::WALL_DENSITY_REST},
              {gpu::SPEC_INTEGRATE_ACCELERATION, t.integrate_acceleration ? 1u : 0u}};
  if (uint32_t open = s.domain.open_mask()) cfg.spec.push_back({gpu::SPEC_OPEN_FACES, open});
  if (m.bodies_move) cfg.spec.push_back({gpu::SPEC_BODIES_MOVE, 1u});  // (only then: other scenes' pipelines unchanged)
  if (m.bodies_turn) cfg.spec.push_back({gpu::SPEC_BODIES_TURN, 1u});  // (turning bodies only)
  // only when it is on, so the other scenes' pipelines are what they were
  if (viscosity == gpu::VISCOSITY_ARTIFICIAL && m.boundary_particles && s.fluid.artificial_wall_friction)
    cfg.spec.push_back({gpu::SPEC_WALL_FRICTION, 1u});
  for (const auto& c : solver.spec_constants()) cfg.spec.push_back(c);
  if (s.fluid.shifting == Shifting::transport_velocity) cfg.spec.push_back({gpu::SPEC_TRANSPORT_VELOCITY, 1u});
  if (m.neighbour_lists) cfg.spec.push_back({gpu::SPEC_NEIGHBOUR_LISTS, 1u});
  // only when one is on, so the other scenes' pipelines are what they were
  const uint32_t pair = (s.fluid.artificial_pressure > 0 ? gpu::PAIR_ARTIFICIAL_PRESSURE : 0u) |
                        (s.fluid.adhesion > 0 && m.boundary_particles ? gpu::PAIR_ADHESION : 0u);
  if (pair) cfg.spec.push_back({gpu::SPEC_PAIR_FORCES, pair});
  return cfg;
}

// `count` reals of a device buffer (float32 or float64 by the run's precision) as doubles.
std::vector<double> read_reals(const gpu::Buffer& b, uint64_t count, bool fp64) {
  std::vector<double> v(count);
  if (fp64) {
    auto r = b.read<double>(count);
    std::copy(r.begin(), r.end(), v.begin());
  } else {
    auto r = b.read<float>(count);
    std::copy(r.begin(), r.end(), v.begin());
  }
  return v;
}

std::vector<FieldRow> field_rows(const Solver& solver, const Model& m) {
  auto rows = shared_fields();
  for (auto& r : solver.fields()) rows.push_back(r);
  for (auto& r : shifting_fields()) rows.push_back(r);
  for (auto& r : continuity_fields()) rows.push_back(r);
  if (m.bodies_move) {
    // moving bodies: every boundary particle's rest position (w: its body), and each body's motion
    rows.push_back({.name = "body_reference", .elem = Elem::real4, .per = Per::boundary,
                    .binding = gpu::B_BODY_REFERENCE, .exists = [](const FieldScope& s) { return s.boundary > 0; }});
    const uint64_t motion = real_bytes_of(m) == 8 ? sizeof(gpu::BodyMotionD) : sizeof(gpu::BodyMotionF);
    rows.push_back({.name = "body_motion", .per = Per::fixed, .binding = gpu::B_BODY_MOTION,
                    .fixed_bytes = motion * m.scene.bodies.size()});
  }
  for (auto& r : surface_tension_fields()) rows.push_back(r);
  // simulation.neighbour_lists (shaders/glsl/neighbour_lists.glsl)
  if (m.neighbour_lists) {
    rows.push_back({.name = "step_neighbours", .elem = Elem::u32, .binding = gpu::B_STEP_NEIGHBOURS,
                    .repeat = m.neighbour_capacity});
    rows.push_back({.name = "step_neighbour_count", .elem = Elem::u32, .binding = gpu::B_STEP_NEIGHBOUR_COUNT,
                    .repeat = 2});
  }
  if (m.scene.fluid.artificial_pressure > 0 || (m.scene.fluid.adhesion > 0 && m.boundary_particles))
    rows.push_back({.name = "pair_forces", .per = Per::fixed, .binding = gpu::B_PAIR_FORCES,
                    .fixed_bytes = 4ull * real_bytes_of(m)});  // the constants of SPEC_PAIR_FORCES' terms
  return rows;
}

}  // namespace

std::vector<std::string> compact_pass_log(const std::vector<std::string>& log) {
  std::vector<std::string> out;
  for (size_t i = 0; i < log.size();) {
    if (log[i].rfind("loop ", 0) == 0) {
      // a loop: its first iteration's passes; later iterations must repeat them
      std::vector<std::vector<std::string>> iterations(1);
      size_t k = i + 1;
      for (; k < log.size() && log[k] != "end loop"; ++k) {
        if (log[k] == "iteration") iterations.emplace_back();
        else iterations.back().push_back(log[k]);
      }
      std::string body;
      for (const auto& x : compact_pass_log(iterations[0])) body += (body.empty() ? "" : ", ") + x;
      bool differ = false;
      for (const auto& it : iterations) differ |= it != iterations[0];
      out.push_back(log[i].substr(5) + " [" + body + "]" + (differ ? " (iterations differ)" : ""));
      i = k + 1;
      continue;
    }
    size_t j = i;
    while (j < log.size() && log[j] == log[i]) ++j;
    out.push_back(j - i == 1 ? log[i] : log[i] + " x" + std::to_string(j - i));
    i = j;
  }
  return out;
}

struct Simulation::Start {
  ParticleSet fluid, boundary;
  uint32_t fluid_count = 0, boundary_count = 0;
  Plan plan;
};

// Everything that can be refused is refused here, before a buffer exists.
Simulation::Start Simulation::start_of(gpu::Context& ctx, const Model& m, const ParticleSet* given) {
  const Scene& s = m.scene;
  if (real_bytes_of(m) == 8 && !ctx.info().float64)
    throw ModelError(s.source + ": error: simulation.precision = \"float64\" needs the shaderFloat64 feature, which " +
                     ctx.info().name + " lacks");
  if (s.fluid.shifting == Shifting::transport_velocity &&
      std::string_view(solver_row(s.simulation.solver).name) != "wcsph")
    throw ModelError(s.source + ": error: fluid.shifting = \"transport_velocity\" works with simulation.solver = "
                     "\"wcsph\" only, not \"" + std::string(solver_row(s.simulation.solver).name) + "\"");
  if (!given) {
    // Refuse a scene that cannot fit before building its particles on the host.
    double estimate = 0;
    for (const auto& b : s.fluid.boxes) {
      double v = 1;
      for (int a = 0; a < m.dimension; ++a) v *= (b.max[a] - b.min[a]) / m.spacing;
      estimate += v;
    }
    for (const auto& sp : s.fluid.spheres)
      estimate += (m.dimension == 3 ? 4.19 : 3.15) * std::pow(sp.radius / m.spacing, m.dimension);
    // counts are 32-bit and the bitonic sort pads to a power of two
    if (estimate >= 2147483648.0)
      throw ModelError(s.source + ": error: the scene asks for about " + std::to_string(uint64_t(estimate)) +
                       " fluid particles (fluid.spacing " + std::to_string(m.spacing) +
                       " m); vksph handles at most 2147483648; enlarge fluid.spacing");
    Plan rough = make_plan(m, static_cast<uint32_t>(estimate * 0.9), 0, ctx.workgroup_size());
    check_fits(ctx, m, rough, "the scene (about " + std::to_string(uint64_t(estimate)) + " fluid particles)");
  }
  Start st;
  st.fluid = given ? *given : make_fluid(m);
  st.boundary = make_boundary(m);
  st.fluid_count = static_cast<uint32_t>(st.fluid.size());
  st.boundary_count = static_cast<uint32_t>(st.boundary.size());
  st.plan = make_plan(m, st.fluid_count, st.boundary_count, ctx.workgroup_size());
  check_fits(ctx, m, st.plan, "the scene (" + std::to_string(st.fluid_count) + " fluid + " +
                                  std::to_string(st.boundary_count) + " boundary particles)");
  return st;
}

Plan make_plan(const Model& m, uint32_t nf, uint32_t nb, uint32_t wg) {
  gpu::ContextOptions o;
  o.plan_only = true;
  o.workgroup_size = wg;
  gpu::Context ctx(o);
  Simulation::Start st;
  st.fluid_count = nf, st.boundary_count = nb;
  Simulation sim(ctx, m, false, std::move(st));
  sim.initialize();
  sim.step(0.0);
  Plan p;
  p.probe_passes = sim.recorded_probe_passes();  // initialize() samples frame 0
  p.fluid = nf;
  p.boundary = nb;
  p.setup_passes = sim.recorded_setup_passes();
  p.step_passes = sim.recorded_step_passes();
  for (const auto& a : ctx.allocations()) p.buffers.push_back({a.name, a.bytes, a.sizing == gpu::Sizing::per_particle});
  return p;
}

Simulation::Simulation(gpu::Context& ctx, const Model& model, bool timing, const ParticleSet* given)
    : Simulation(ctx, model, timing, start_of(ctx, model, given)) {}

Simulation::Simulation(gpu::Context& ctx, const Model& model, bool timing, Start&& st)
    : ctx_(&ctx), model_(model), solver_(solver_row(model.scene.simulation.solver).make(model_)),
      traits_(solver_row(model.scene.simulation.solver).traits), cfg_(pass_config_of(model_, traits_, *solver_)),
      real_bytes_(real_bytes_of(model)), fluid_count_(st.fluid_count), boundary_count_(st.boundary_count),
      partial_count_((st.fluid_count + ctx.workgroup_size() - 1) / ctx.workgroup_size()),
      boundary_positions_(std::move(st.boundary.position)), boundary_body_(std::move(st.boundary.body)),
      initial_fluid_(std::move(st.fluid)),
      plan_(std::move(st.plan)),
      params_(ctx, sizeof(gpu::SimParamsD), "params"),
      stats_buf_(ctx, sizeof(gpu::Stats), "stats"),
      partials_(ctx, sizeof(gpu::StatsPartial) * (partial_count_ + 1), "stats_partials", gpu::Sizing::per_particle),
      fluid_(ctx, fluid_count_, real_bytes_, "", gpu::Sizing::per_particle),
      boundary_(ctx, boundary_count_, real_bytes_, "boundary_", gpu::Sizing::fixed),
      grid_(ctx, fluid_count_, model_.cell_count, model_.scene.simulation.grid_sort, "", gpu::Sizing::per_particle),
      boundary_grid_(ctx, boundary_count_, model_.cell_count, model_.scene.simulation.grid_sort, "boundary_",
                     gpu::Sizing::fixed),
      fields_(ctx, model_, field_rows(*solver_, model_), fluid_count_, boundary_count_),
      fluid_set_(ctx), boundary_set_(ctx),
      probes_(model_.scene.probes.empty() ? nullptr : std::make_unique<ProbeSampler>(ctx, model_, real_bytes_)),
      stream_(ctx, timing) {
  // The fluid set: every buffer the step's passes read or write.
  bind_fluid(fluid_set_);
  if (probes_) bind_fluid(probes_->bindings()), probes_->bind_buffers();  // the probe passes' set
  // The boundary set: the boundary particles at the fluid slots, for their (one-off) grid build.
  boundary_set_.bind(gpu::B_PARAMS, params_).bind(gpu::B_POSITION, boundary_.position)
      .bind(gpu::B_VELOCITY, boundary_.velocity).bind(gpu::B_ID, boundary_.id)
      .bind(gpu::B_POSITION_SORTED, boundary_.position_sorted).bind(gpu::B_VELOCITY_SORTED, boundary_.velocity_sorted)
      .bind(gpu::B_ID_SORTED, boundary_.id_sorted).bind(gpu::B_STATS, stats_buf_);
  boundary_grid_.bind(boundary_set_);
  if (moving_boundary())  // the move pass: rest positions and the bodies' motion
    boundary_set_.bind(gpu::B_BODY_REFERENCE, fields_["body_reference"]).bind(gpu::B_BODY_MOTION, fields_["body_motion"]);
  timing_ = timing;
  upload_params();
  set_clock(0, 0);
}

Simulation::~Simulation() = default;

StepEnv Simulation::env() {
  StepEnv e{*ctx_, stream_, model_, cfg_, fluid_set_, fields_, grid_, fluid_,
            fluid_count_, boundary_count_, partial_count_, real_bytes_};
  if (moving_boundary()) e.move_bodies = [this] { record_move_bodies(); };
  return e;
}

void Simulation::upload_body_motion(double t) {
  body_time_ = t;
  if (ctx_->planning()) return;
  const Scene& s = model_.scene;
  const Vec3& gv = s.simulation.gravity;
  const double g = std::sqrt(gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2]);
  std::vector<double> rows;  // 7 real4 per body: gpu::BodyMotion's members in order
  for (const Body& b : s.bodies) {
    RigidMotion m = rigid_motion(body_pose(b, t, g, model_.dimension));
    for (const Vec3& v : {m.rotation[0], m.rotation[1], m.rotation[2], m.translation, m.velocity, m.angular_velocity,
                          m.centre})
      rows.insert(rows.end(), {v[0], v[1], v[2], 0.0});
  }
  auto bytes = pack_reals(rows, cfg_.fp64);
  fields_["body_motion"].upload(bytes.data(), bytes.size());
}

void Simulation::record_move_bodies() {
  gpu::StepPush q{};
  q.n = boundary_count_;
  stream_.dispatch(ctx_->pipeline("move_bodies", cfg_.fp64, cfg_.spec), boundary_set_, q, boundary_count_);
  boundary_grid_.record_build(stream_, boundary_set_, cfg_, boundary_, 4 * real_bytes_);  // the re-sort
}

std::vector<Vec3> Simulation::boundary_now() const {
  if (!moving_boundary()) return boundary_positions_;
  auto ids = boundary_.id.read<uint32_t>(boundary_count_);
  const std::vector<double> x = read_reals(boundary_.position, 4ull * boundary_count_, cfg_.fp64);
  std::vector<Vec3> out(boundary_count_);
  for (uint32_t k = 0; k < boundary_count_; ++k) out[ids[k]] = {x[4ull * k], x[4ull * k + 1], x[4ull * k + 2]};
  return out;
}

void Simulation::bind_fluid(gpu::Bindings& f) const {
  f.bind(gpu::B_PARAMS, params_).bind(gpu::B_POSITION, fluid_.position).bind(gpu::B_VELOCITY, fluid_.velocity)
      .bind(gpu::B_ID, fluid_.id).bind(gpu::B_POSITION_SORTED, fluid_.position_sorted)
      .bind(gpu::B_VELOCITY_SORTED, fluid_.velocity_sorted).bind(gpu::B_ID_SORTED, fluid_.id_sorted)
      .bind(gpu::B_STATS, stats_buf_).bind(gpu::B_PARTIALS, partials_)
      .bind(gpu::B_BOUNDARY_POSITION, boundary_.position)
      .bind(gpu::B_BOUNDARY_CELL_START, boundary_grid_.cell_start())
      .bind(gpu::B_BOUNDARY_CELL_END, boundary_grid_.cell_end());
  // the bodies' velocity and the boundary's make_boundary index, in sorted order: read only under
  // BODIES_MOVE, bound always (the passes declare them; static walls: velocity 0)
  f.bind(gpu::B_BOUNDARY_VELOCITY, boundary_.velocity).bind(gpu::B_BOUNDARY_ID, boundary_.id);
  fields_.bind(f);
  // compute_forces and integrate declare the transport velocity's a_b, read only under
  // SPEC_TRANSPORT_VELOCITY; without it the slot holds the acceleration array (never read there)
  if (!f.bound(gpu::B_TRANSPORT_ACCELERATION)) f.bind(gpu::B_TRANSPORT_ACCELERATION, fields_["acceleration"]);
  // compute_wall_pressure declares the turning bodies' arrays, read only under SPEC_BODIES_TURN;
  // without them the slots hold the acceleration array (never read there)
  for (uint32_t b : {gpu::B_BODY_REST_OFFSET, gpu::B_BODY_REFERENCE, gpu::B_BODY_MOTION})
    if (!f.bound(b)) f.bind(b, fields_["acceleration"]);
  // compute_forces and add_surface_tension declare the pair forces' block, read only under
  // SPEC_PAIR_FORCES, and add_surface_tension the colour gradient, read only under CSF; without them
  // the slots hold the acceleration array (never read there)
  if (!f.bound(gpu::B_PAIR_FORCES)) f.bind(gpu::B_PAIR_FORCES, fields_["acceleration"]);
  if (!f.bound(gpu::B_COLOUR_GRADIENT)) f.bind(gpu::B_COLOUR_GRADIENT, fields_["acceleration"]);
  // the loops declare the step's neighbour lists (and DFSPH's wall passes their walls' lists), read
  // only under SPEC_NEIGHBOUR_LISTS; without them the slots hold the acceleration array (never read there)
  for (uint32_t b : {gpu::B_STEP_NEIGHBOURS, gpu::B_STEP_NEIGHBOUR_COUNT, gpu::B_DFSPH_WALL_NEIGHBOURS,
                     gpu::B_DFSPH_WALL_NEIGHBOUR_COUNT})
    if (!f.bound(b)) f.bind(b, fields_["acceleration"]);
  grid_.bind(f);
}

std::vector<std::vector<uint32_t>> Simulation::neighbour_lists(uint32_t max_per_particle) const {
  const uint32_t n = fluid_count_, K = max_per_particle;
  gpu::Buffer list(*ctx_, 4ull * K * n, "neighbour_list"), count(*ctx_, 4ull * n, "neighbour_list_count");
  gpu::Bindings set(*ctx_);
  bind_fluid(set);
  set.bind(gpu::B_NEIGHBOUR_LIST, list).bind(gpu::B_NEIGHBOUR_COUNT, count);
  gpu::Stream s(*ctx_);
  s.begin();
  gpu::NeighbourListPush p{};
  p.n = n;
  p.max_neighbours = K;
  s.dispatch(ctx_->pipeline("list_neighbours", cfg_.fp64, cfg_.spec), set, p, n);
  s.submit_and_wait();
  auto ids = fluid_.id.read<uint32_t>(n);
  auto l = list.read<uint32_t>(uint64_t(K) * n);
  auto c = count.read<uint32_t>(n);
  std::vector<std::vector<uint32_t>> out(n);
  for (uint32_t i = 0; i < n; ++i) {
    auto& v = out[ids[i]];
    for (uint32_t k = 0; k < std::min(c[i], K); ++k) v.push_back(l[uint64_t(i) * K + k]);
    if (c[i] > K) v.push_back(UINT32_MAX);  // marks an overflow
  }
  return out;
}

std::vector<Simulation::StepNeighbours> Simulation::step_neighbour_lists() const {
  if (!model_.neighbour_lists) throw std::logic_error("step_neighbour_lists: simulation.neighbour_lists is off");
  const uint32_t n = fluid_count_, K = model_.neighbour_capacity;
  std::vector<StepNeighbours> out(n);
  if (n == 0) return out;
  auto ids = fluid_.id.read<uint32_t>(n);
  auto bids = boundary_count_ ? boundary_.id.read<uint32_t>(boundary_count_) : std::vector<uint32_t>{};
  auto list = fields_["step_neighbours"].read<uint32_t>(uint64_t(K) * n);
  auto count = fields_["step_neighbour_count"].read<uint32_t>(2ull * n);
  for (uint32_t i = 0; i < n; ++i) {
    StepNeighbours& o = out[ids[i]];
    o.fluid_count = count[2ull * i], o.boundary_count = count[2ull * i + 1];
    for (uint32_t k = 0; k < std::min(o.fluid_count + o.boundary_count, K); ++k) {
      uint32_t j = list[uint64_t(i) * K + k];
      if (k < o.fluid_count) o.fluid.push_back(ids.at(j));
      else o.boundary.push_back(bids.at(j));
    }
  }
  return out;
}

void Simulation::upload_params() {
  const Scene& s = model_.scene;
  auto fill = [&](auto& p, auto to4) {
    p.domain_min = to4(s.domain.min);
    p.domain_max = to4(s.domain.max);
    p.grid_min = to4(model_.grid_min);
    p.cell_size = to4(model_.cell_size);
    p.gravity = to4(s.simulation.gravity);
    p.support = model_.support;
    p.kernel_norm = model_.kernel.norm;
    p.kernel_grad_norm = model_.kernel.grad_norm;
    p.kernel_lap_norm = model_.kernel.lap_norm;
    p.mass = model_.mass;
    p.rest_density = s.fluid.rest_density;
    p.eos_stiffness = model_.eos_stiffness;
    p.speed_of_sound = model_.speed_of_sound;
    p.viscosity = s.fluid.viscosity;
    p.artificial_alpha = s.fluid.artificial_alpha;
    p.restitution = s.domain.restitution;
    p.boundary_volume = model_.boundary_volume;
    p.wall_thickness = model_.wall_layers * model_.spacing;
    p.surface_tension = surface_tension_coefficient(model_);
    p.grid_dim_x = model_.grid_dims[0];
    p.grid_dim_y = model_.grid_dims[1];
    p.grid_dim_z = model_.grid_dims[2];
    p.cell_count = model_.cell_count;
    p.fluid_count = fluid_count_;
    p.boundary_count = boundary_count_;
    p.neighbour_capacity = model_.neighbour_capacity;
    solver_->fill_params(p);
    fill_shifting_params(p, model_);
    fill_continuity_params(p, model_);
  };
  if (cfg_.fp64) {
    gpu::SimParamsD p{};
    fill(p, [](const Vec3& v) { return gpu::Double4{v[0], v[1], v[2], 0.0}; });
    params_.upload(&p, sizeof p);
  } else {
    gpu::SimParamsF p{};
    fill(p, [](const Vec3& v) { return gpu::Float4{float(v[0]), float(v[1]), float(v[2]), 0.0f}; });
    params_.upload(&p, sizeof p);
  }
  if (fields_.has("pair_forces") && !ctx_->planning()) {
    // Monaghan 2000: R = eps |p_EOS(0)| / rho0^2 (Tait: B; linear: k rho0), f = W(r) / W(dx);
    // Akinci, Akinci & Teschner 2013, eq. 7: A's normalisation 0.007 / H^3.25 (2D: / H^2.25), times beta
    const double rho0 = s.fluid.rest_density, H = model_.support;
    const double tension = s.fluid.eos == Eos::tait ? model_.eos_stiffness : model_.eos_stiffness * rho0;
    const double w_dx = kernel_w(s.simulation.kernel, model_.kernel, model_.spacing);
    const double adhesion = s.fluid.adhesion * 0.007 / std::pow(H, model_.dimension + 0.25);
    auto bytes = pack_reals({s.fluid.artificial_pressure * tension / (rho0 * rho0), 1.0 / w_dx, adhesion, 0.0}, cfg_.fp64);
    fields_["pair_forces"].upload(bytes.data(), bytes.size());
  }
}

void Simulation::set_state(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                           const std::vector<uint32_t>& ids, const std::vector<uint8_t>& active,
                           const FieldState* saved) {
  std::vector<double> w(position.size(), 1.0);
  for (size_t i = 0; i < active.size(); ++i) w[i] = active[i] ? 1.0 : 0.0;
  auto pos = pack4(position, w, cfg_.fp64);
  auto vel = pack4(velocity, {}, cfg_.fp64);
  fluid_.position.upload(pos.data(), pos.size());
  fluid_.velocity.upload(vel.data(), vel.size());
  fluid_.id.upload(ids.data(), ids.size() * 4);

  // Static boundary particles: their grid is built once, here. Moving bodies: placed at time() by
  // the move pass from their rest positions (w: the body), the grid re-sorted every step.
  if (boundary_count_ > 0 && !ctx_->planning()) {
    if (moving_boundary()) {
      std::vector<double> body(boundary_body_.begin(), boundary_body_.end());
      auto ref = pack4(boundary_positions_, body, cfg_.fp64);
      fields_["body_reference"].upload(ref.data(), ref.size());
    } else {
      auto bpos = pack4(boundary_positions_, std::vector<double>(boundary_count_, 1.0), cfg_.fp64);
      boundary_.position.upload(bpos.data(), bpos.size());
      std::vector<uint32_t> bid(boundary_count_);
      for (uint32_t i = 0; i < boundary_count_; ++i) bid[i] = i;
      boundary_.id.upload(bid.data(), bid.size() * 4);
    }
  }
  if (moving_boundary()) upload_body_motion(time_);
  stream_.set_timing(false);  // setup is not a step
  stream_.take_log();
  stream_.begin();
  if (boundary_count_ > 0) {
    if (moving_boundary()) {
      record_move_bodies();
    } else {
      stream_.fill(boundary_.velocity, 0);
      boundary_grid_.record_build(stream_, boundary_set_, cfg_, boundary_, 4 * real_bytes_);
    }
    // the walls at rest, (rho_b, p_b / rho_b^2) = (rho0, 0), and the solver's host data, in the
    // boundary grid's sorted order (the sort is only known on the device; moving bodies: in
    // make_boundary order, read through B_BOUNDARY_ID)
    stream_.submit_and_wait();
    if (!ctx_->planning()) {
      auto order = boundary_.id.read<uint32_t>(boundary_count_);
      if (moving_boundary())
        for (uint32_t k = 0; k < boundary_count_; ++k) order[k] = k;
      std::vector<double> rest(2ull * boundary_count_);
      for (uint32_t k = 0; k < boundary_count_; ++k) rest[2 * k] = model_.scene.fluid.rest_density;
      auto bytes = pack_reals(rest, cfg_.fp64);
      fields_["boundary_pressure"].upload(bytes.data(), bytes.size());
      solver_->prepare(env(), boundary_positions_, order);
    }
    stream_.begin();
  } else {
    stream_.fill(boundary_grid_.cell_start(), gpu::CELL_EMPTY);
  }
  record_clear_stats();
  gpu::StepPush p{};
  p.n = fluid_count_;
  p.flags = gpu::FLAG_EOS_PRESSURE;
  // A resume puts the checkpointed fields back in the saved order (that of the positions above);
  // the setup carries them through its sort (StepEnv::resumed).
  StepEnv e = env();
  e.resumed = saved != nullptr;
  if (saved)
    for (const auto& [name, bytes] : *saved) fields_[name].upload(bytes.data(), bytes.size());
  solver_->record_setup(e, p);
  stream_.submit_and_wait();
  read_stats();
  setup_log_ = compact_pass_log(stream_.take_log());
  pressure_sort_stale_ = false;
}

void Simulation::initialize() {
  std::vector<uint32_t> ids(ctx_->planning() ? 0 : fluid_count_);
  for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
  set_state(initial_fluid_.position, initial_fluid_.velocity, ids, {});
  set_clock(0, 0);
  if (probes_) {
    // frame 0 is the probes' first sample (t = 0)
    probes_->restore_state({}, -1.0);
    stream_.begin();
    probes_->record(stream_, cfg_, 0, 0.0, false);
    stream_.submit_and_wait();
    probe_log_ = compact_pass_log(stream_.take_log());
  }
}

void Simulation::set_clock(double time, uint64_t steps) {
  time_ = time, steps_ = steps;
  if (probes_) probes_->retime(steps, time);
}

std::vector<ProbeRow> Simulation::take_probe_rows() { return probes_ ? probes_->take_rows() : std::vector<ProbeRow>{}; }

std::vector<uint8_t> Simulation::probe_state() const { return probes_ ? probes_->state() : std::vector<uint8_t>{}; }

void Simulation::sample_probes_for_checkpoint() {
  if (!probes_ || !probes_->needs_sample_of(steps_)) return;
  stream_.begin();
  probes_->record(stream_, cfg_, steps_, time_, pressure_sort_stale_);
  stream_.submit_and_wait();
  stream_.take_log();
}

void Simulation::restore_probe_state(const std::vector<uint8_t>& bytes) {
  if (probes_) probes_->restore_state(bytes, time_);
}

std::vector<double> Simulation::measure_probes() {
  if (!probes_) return {};
  stream_.begin();
  probes_->record_measurement(stream_, cfg_, pressure_sort_stale_);
  stream_.submit_and_wait();
  stream_.take_log();
  return probes_->read_measurement();
}

void Simulation::record_clear_stats() {
  stream_.fill(stats_buf_, 0);
  stream_.fill(stats_buf_, gpu::NO_PARTICLE, offsetof(gpu::Stats, bad_id), 4);
}

gpu::StepPush Simulation::step_push(double dt) const {
  gpu::StepPush p{};
  p.n = fluid_count_;
  p.dt = static_cast<float>(dt);
  uint64_t bits;
  std::memcpy(&bits, &dt, 8);
  p.dt_lo = static_cast<uint32_t>(bits);
  p.dt_hi = static_cast<uint32_t>(bits >> 32);
  return p;
}

void Simulation::step(double dt) {
  gpu::StepPush p = step_push(dt);
  bool timed = timing_ && steps_ % 8 == 0;
  stream_.set_timing(timed);
  timed_steps_ += timed;
  stream_.take_log();
  if (moving_boundary()) upload_body_motion(time_ + dt);  // the pose the step's end moves the bodies to
  stream_.begin();
  record_clear_stats();
  // probes: a step that crosses a sample time samples the states before (unless the last step did) and after it
  const bool sampled = probes_ && probes_->crosses(time_, time_ + dt);
  if (sampled && !probes_->has_sample_of(steps_)) probes_->record(stream_, cfg_, steps_, time_, pressure_sort_stale_);
  stream_.take_log();  // the probe passes are listed apart (probe_log_)
  solver_->record_step(env(), p);
  record_shifting(env(), p);  // fluid.shifting: the particles move at the step's end
  auto log = stream_.take_log();
  if (sampled) probes_->record(stream_, cfg_, steps_ + 1, time_ + dt, traits_.pressure_before_sort);
  stream_.submit_and_wait();
  read_stats();
  stats_.solver = solver_->finish_step();
  step_log_ = compact_pass_log(log);
  if (sampled) probe_log_ = compact_pass_log(stream_.take_log());
  pressure_sort_stale_ = traits_.pressure_before_sort;
  time_ += dt;
  ++steps_;
}

void Simulation::shift(double dt) {
  stream_.set_timing(false);
  stream_.take_log();
  stream_.begin();
  record_shifting(env(), step_push(dt));
  stream_.submit_and_wait();
  read_stats();
  stream_.take_log();
}

void Simulation::set_outflow(uint64_t n) {
  outflow_ = n;
  stats_.outflow = n;
  uint32_t inactive = fluid_count_ - stats_.active;
  stats_.lost = static_cast<uint32_t>(inactive - std::min<uint64_t>(n, inactive));
}

void Simulation::read_stats() {
  gpu::Stats st;
  stats_buf_.download(&st, sizeof st);
  auto f = [](uint32_t bits) {
    float x;
    std::memcpy(&x, &bits, 4);
    return double(x);
  };
  stats_.max_speed = std::sqrt(f(st.max_speed2_bits));
  stats_.max_accel = std::sqrt(f(st.max_accel2_bits));
  stats_.max_compression = f(st.max_compression_bits);
  stats_.max_compression_id = st.max_compression_id;
  stats_.active = st.active_count;
  outflow_ += st.outflow_count;
  stats_.outflow = outflow_;
  stats_.lost = static_cast<uint32_t>(fluid_count_ - st.active_count - std::min<uint64_t>(outflow_, fluid_count_ - st.active_count));
  stats_.mean_compression = st.active_count ? st.sum_compression / st.active_count : 0.0;
  stats_.kinetic_energy = st.kinetic_energy;
  stats_.potential_energy = st.potential_energy;
  stats_.bad_pass = st.bad_pass;
  stats_.bad_id = st.bad_id;
  for (int a = 0; a < 3; ++a) stats_.outside[2 * a] = st.outside_low[a], stats_.outside[2 * a + 1] = st.outside_high[a];
}

TimeStepChoice Simulation::next_dt() const {
  const Scene& s = model_.scene;
  if (s.time_step.mode == TimeStepMode::fixed) return {s.time_step.dt, "fixed"};
  const double h = model_.smoothing_length, cfl = s.time_step.cfl;
  TimeStepChoice c{s.time_step.dt, "max_dt"};
  auto consider = [&](double dt, const char* why) {
    if (dt > 0 && std::isfinite(dt) && dt < c.dt) c = {dt, why};
  };
  if (stats_.max_speed > 0) consider(cfl * h / stats_.max_speed, "cfl_velocity");
  if (stats_.max_accel > 0) consider(0.25 * std::sqrt(h / stats_.max_accel), "force");
  bool physical_viscosity = model_.viscosity_pass && s.fluid.viscosity_model != ViscosityModel::artificial;
  if (physical_viscosity) consider(0.125 * h * h / s.fluid.viscosity, "viscous");
  if (traits_.acoustic_dt) consider(cfl * h / model_.speed_of_sound, "acoustic");
  return c;
}

io::Frame Simulation::frame(uint64_t index) const {
  const uint32_t n = fluid_count_;
  io::Frame fr;
  fr.index = index;
  fr.time = time_;
  fr.float64 = cfg_.fp64;
  auto ids = fluid_.id.read<uint32_t>(n);
  auto get = [&](const gpu::Buffer& b, uint32_t comps) { return read_reals(b, uint64_t(n) * comps, cfg_.fp64); };
  auto pos = get(fluid_.position, 4);
  // Output is in stable-id order (ids are a permutation of 0..n-1).
  std::vector<uint32_t> where(n);
  for (uint32_t i = 0; i < n; ++i) where[ids[i]] = i;
  auto real_array = [&](const std::string& name, const std::vector<double>& src, uint32_t comps) {
    const uint32_t out = comps == 4 ? 3 : comps;  // real4 arrays are exported as vectors
    io::PointArray a{name, int(out), io::PointArray::Type::real, {}, {}};
    a.real.resize(uint64_t(out) * n);
    for (uint32_t k = 0; k < n; ++k)
      for (uint32_t c = 0; c < out; ++c) a.real[uint64_t(out) * k + c] = src[uint64_t(comps) * where[k] + c];
    return a;
  };
  // A field-table row as the run holds it, in sorted order.
  auto row_values = [&](const FieldRow& r) {
    auto v = get(fields_[r.name], components_of(r.elem));
    if (pressure_sort_stale_ && std::string_view(r.name) == "pressure") {
      // the solver's pressures are in the order before the step's re-sort: follow the sort's pairs
      auto pairs = grid_.pairs().read<uint32_t>(2ull * n);
      std::vector<double> q(n);
      for (uint32_t i = 0; i < n; ++i) q[i] = v[pairs[2ull * i + 1]];
      v.swap(q);
    }
    return v;
  };
  fr.points.resize(3ull * n);
  for (uint32_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) fr.points[3ull * k + c] = pos[4ull * where[k] + c];
  io::PointArray id{"id", 1, io::PointArray::Type::int64, {}, {}};
  id.integer.resize(n);
  for (uint32_t k = 0; k < n; ++k) id.integer[k] = k;
  fr.arrays.push_back(std::move(id));
  fr.arrays.push_back(real_array("velocity", get(fluid_.velocity, 4), 4));
  for (const auto& r : fields_.rows())
    if (r.exported == Export::always) fr.arrays.push_back(real_array(r.name, row_values(r), components_of(r.elem)));
  // output.fields in the scene's order: table rows, then the fields derived from them
  const Scene& s = model_.scene;
  for (const auto& field : s.output.fields) {
    const FieldRow* r = fields_.row(field);
    if (r && r->exported == Export::requested) {
      fr.arrays.push_back(real_array(field, row_values(*r), components_of(r->elem)));
    } else if (field == "density_error") {
      auto e = row_values(*fields_.row("density"));
      for (auto& x : e) x = x / s.fluid.rest_density - 1.0;
      fr.arrays.push_back(real_array("density_error", e, 1));
    } else if (field == "active") {
      io::PointArray a{"active", 1, io::PointArray::Type::uint8, {}, {}};
      a.integer.resize(n);
      for (uint32_t k = 0; k < n; ++k) a.integer[k] = pos[4ull * where[k] + 3] != 0.0 ? 1 : 0;
      fr.arrays.push_back(std::move(a));
    } else if (field == "neighbours") {
      gpu::Stream s2(*ctx_);
      s2.begin();
      gpu::StepPush q{};
      q.n = n;
      s2.dispatch(ctx_->pipeline("count_neighbours", cfg_.fp64, cfg_.spec), fluid_set_, q, n);
      s2.submit_and_wait();
      auto cnt = fields_["neighbour_count"].read<uint32_t>(n);
      io::PointArray a{"neighbours", 1, io::PointArray::Type::int32, {}, {}};
      a.integer.resize(n);
      for (uint32_t k = 0; k < n; ++k) a.integer[k] = cnt[where[k]];
      fr.arrays.push_back(std::move(a));
    }
  }
  return fr;
}

io::Frame Simulation::boundary_frame(uint64_t index) const {
  io::Frame fr;
  fr.index = index;
  fr.time = time_;
  fr.float64 = cfg_.fp64;
  for (const auto& p : boundary_now()) fr.points.insert(fr.points.end(), p.begin(), p.end());
  io::PointArray id{"id", 1, io::PointArray::Type::int64, {}, {}};
  for (size_t i = 0; i < boundary_positions_.size(); ++i) id.integer.push_back(int64_t(i));
  fr.arrays.push_back(std::move(id));
  if (moving_boundary()) {  // the velocity the wall terms see (the move pass's), in make_boundary order
    auto ids = boundary_.id.read<uint32_t>(boundary_count_);
    const std::vector<double> u = read_reals(boundary_.velocity, 4ull * boundary_count_, cfg_.fp64);
    io::PointArray v{"velocity", 3, io::PointArray::Type::real, {}, {}};
    v.real.resize(3ull * boundary_count_);
    for (uint32_t k = 0; k < boundary_count_; ++k)
      for (int c = 0; c < 3; ++c) v.real[3ull * ids[k] + c] = u[4ull * k + c];
    fr.arrays.push_back(std::move(v));
  }
  if (!model_.scene.bodies.empty()) {  // (scenes without bodies keep their boundary.vtu as it was)
    io::PointArray body{"body", 1, io::PointArray::Type::int32, {}, {}};
    for (uint32_t k : boundary_body_) body.integer.push_back(int64_t(k));
    fr.arrays.push_back(std::move(body));
  }
  return fr;
}

std::vector<BodyLoad> Simulation::body_loads() const {
  const Scene& sc = model_.scene;
  std::vector<BodyLoad> out(sc.bodies.size());
  if (out.empty()) return out;
  if (!traits_.pressure_force || !traits_.wall_density_own || boundary_count_ == 0) {
    for (auto& l : out) l.force = l.torque = {NAN, NAN, NAN};
    return out;
  }
  const int d = model_.dimension;
  const double H = model_.support, psi = sc.fluid.rest_density * model_.boundary_volume;
  io::Frame fr = frame(0);
  const auto& rho = fr.arrays[2].real;
  const auto& p = fr.arrays[3].real;
  // p_b / rho_b^2 per boundary particle, from the boundary grid's sorted order
  auto order = boundary_.id.read<uint32_t>(boundary_count_);
  std::vector<double> pb(boundary_count_, 0.0);
  {
    const std::vector<double> v = read_reals(fields_["boundary_pressure"], 2ull * boundary_count_, cfg_.fp64);
    for (uint32_t k = 0; k < boundary_count_; ++k) pb[order[k]] = v[2ull * k + 1];
  }
  // fluid particles binned in cells of one support radius
  std::map<std::array<long, 3>, std::vector<uint32_t>> cells;
  auto cell_of = [&](const double* x) {
    std::array<long, 3> c{0, 0, 0};
    for (int a = 0; a < d; ++a) c[a] = static_cast<long>(std::floor(x[a] / H));
    return c;
  };
  const uint32_t n = fluid_count_;
  auto pos_w = fluid_.position.read<uint8_t>(uint64_t(n) * 4 * real_bytes_);  // (w: active, device order)
  auto ids = fluid_.id.read<uint32_t>(n);
  std::vector<bool> live(n, true);
  for (uint32_t i = 0; i < n; ++i) {
    double w;
    if (cfg_.fp64) std::memcpy(&w, &pos_w[(4ull * i + 3) * 8], 8);
    else {
      float wf;
      std::memcpy(&wf, &pos_w[(4ull * i + 3) * 4], 4);
      w = wf;
    }
    live[ids[i]] = w != 0.0;
  }
  for (uint32_t i = 0; i < n; ++i)
    if (live[i]) cells[cell_of(&fr.points[3ull * i])].push_back(i);

  const long reach_z = d == 3 ? 1 : 0;
  const std::vector<Vec3> boundary = boundary_now();  // where the bodies are now
  const Vec3& gv = sc.simulation.gravity;
  const double gn = std::sqrt(gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2]);
  for (uint32_t b = 0; b < boundary_count_; ++b) {
    const uint32_t body = boundary_body_[b];
    if (body == 0) continue;
    const Vec3& xb = boundary[b];
    const BodyPose pose = body_pose(sc.bodies[body - 1], body_time_, gn, d);  // the torque's pivot, moved
    const Vec3 pivot{pose.pivot[0] + pose.displacement[0], pose.pivot[1] + pose.displacement[1],
                     pose.pivot[2] + pose.displacement[2]};
    auto c = cell_of(xb.data());
    Vec3 f{0, 0, 0};
    for (long dz = -reach_z; dz <= reach_z; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (uint32_t i : it->second) {
            Vec3 r{0, 0, 0};
            double r2 = 0;
            for (int a = 0; a < d; ++a) r[a] = fr.points[3ull * i + a] - xb[a], r2 += r[a] * r[a];
            if (r2 >= H * H || r2 == 0) continue;
            const double rl = std::sqrt(r2);
            const double g = kernel_dw(sc.simulation.kernel, model_.kernel, rl) / rl;
            const double s = model_.mass * psi * (p[i] / (rho[i] * rho[i]) + pb[b]) * g;
            for (int a = 0; a < d; ++a) f[a] += s * r[a];
          }
        }
    BodyLoad& l = out[body - 1];
    Vec3 arm{xb[0] - pivot[0], xb[1] - pivot[1], xb[2] - pivot[2]};
    for (int a = 0; a < 3; ++a) l.force[a] += f[a];
    l.torque[0] += arm[1] * f[2] - arm[2] * f[1];
    l.torque[1] += arm[2] * f[0] - arm[0] * f[2];
    l.torque[2] += arm[0] * f[1] - arm[1] * f[0];
  }
  return out;
}

std::optional<ParticleProbe> Simulation::find_particle(uint32_t id) const {
  io::Frame fr = frame(0);
  if (id >= fr.count()) return std::nullopt;
  ParticleProbe p;
  p.id = id;
  for (int c = 0; c < 3; ++c) {
    p.position[c] = fr.points[3ull * id + c];
    p.velocity[c] = fr.arrays[1].real[3ull * id + c];
  }
  p.density = fr.arrays[2].real[id];
  p.pressure = fr.arrays[3].real[id];
  return p;
}

Simulation::FieldState Simulation::checkpointed_fields() const {
  FieldState out;
  for (const auto& name : fields_.checkpointed())
    out[name] = fields_[name].read<uint8_t>(fields_.bytes(name));
  return out;
}

std::vector<uint8_t> Simulation::raw_state(const std::string& which) const {
  const gpu::Buffer& b = which == "position" ? fluid_.position : which == "velocity" ? fluid_.velocity : fluid_.id;
  uint64_t bytes = which == "id" ? 4ull * fluid_count_ : uint64_t(fluid_count_) * 4 * real_bytes_;
  return b.read<uint8_t>(bytes);
}

std::vector<std::string> Simulation::restore_raw_state(const std::vector<uint8_t>& position,
                                                       const std::vector<uint8_t>& velocity,
                                                       const std::vector<uint8_t>& id, const FieldState& fields) {
  uint64_t r4 = uint64_t(fluid_count_) * 4 * real_bytes_;
  if (position.size() != r4 || velocity.size() != r4 || id.size() != 4ull * fluid_count_)
    throw std::runtime_error("checkpoint does not match the scene's particle count or precision");
  FieldState saved;
  std::vector<std::string> missing;
  for (const auto& name : fields_.checkpointed()) {
    auto it = fields.find(name);
    if (it == fields.end()) {
      missing.push_back(name);
      continue;
    }
    if (it->second.size() != fields_.bytes(name))
      throw std::runtime_error("checkpoint's " + name + " does not match the scene's particle count or precision");
    saved.insert(*it);
  }
  // Decode to host vectors and go through set_state, which rebuilds the grid and forces.
  std::vector<Vec3> pos(fluid_count_), vel(fluid_count_);
  std::vector<uint8_t> active(fluid_count_);
  std::vector<uint32_t> ids(fluid_count_);
  std::memcpy(ids.data(), id.data(), id.size());
  for (uint32_t i = 0; i < fluid_count_; ++i) {
    double q[4], u[4];
    if (cfg_.fp64) {
      std::memcpy(q, &position[i * 32ull], 32);
      std::memcpy(u, &velocity[i * 32ull], 32);
    } else {
      float a[4], b[4];
      std::memcpy(a, &position[i * 16ull], 16);
      std::memcpy(b, &velocity[i * 16ull], 16);
      for (int c = 0; c < 4; ++c) q[c] = a[c], u[c] = b[c];
    }
    pos[i] = {q[0], q[1], q[2]};
    vel[i] = {u[0], u[1], u[2]};
    active[i] = q[3] != 0.0;
  }
  // all or nothing: a part of the evolved state with the rest recomputed would be neither run
  set_state(pos, vel, ids, active, missing.empty() ? &saved : nullptr);
  return missing;
}

const std::map<std::string, double>& Simulation::pass_ms() const { return stream_.pass_ms(); }

std::map<std::string, double> Simulation::pass_ms_per_step() const {
  std::map<std::string, double> out;
  if (timed_steps_ == 0) return out;
  for (const auto& [k, v] : stream_.pass_ms()) out[k] = v / double(timed_steps_);
  return out;
}

}  // namespace vksph
