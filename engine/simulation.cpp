#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace vksph {

using gpu::Buffer;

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
  return "none";
}

namespace {

uint32_t real_bytes_of(const Model& m) { return m.scene.simulation.precision == Precision::float64 ? 8 : 4; }

std::vector<std::string> grid_passes(uint32_t n, GridSort sort) {
  std::vector<std::string> v{"hash_particles"};
  if (sort == GridSort::counting) {
    v.insert(v.end(), {"count_cells", "scan_blocks", "scan_block_sums", "add_block_offsets", "scatter_cells",
                       "rank_cells", "scatter_cells"});
  } else {
    uint32_t p = next_pow2(std::max<uint32_t>(n, 1)), stages = 0;
    for (uint32_t k = 2; k <= p; k <<= 1)
      for (uint32_t j = k >> 1; j > 0; j >>= 1) ++stages;
    v.push_back("bitonic_sort x" + std::to_string(stages));
  }
  v.push_back("find_cell_ranges");
  v.push_back("reorder_particles");
  return v;
}

}  // namespace

bool has_wall_pressure_pass(const Model& m, uint32_t boundary_count) {
  return boundary_count > 0 && m.scene.simulation.solver == Solver::wcsph;
}

Plan make_plan(const Model& m, uint32_t nf, uint32_t nb, uint32_t wg) {
  Plan p;
  p.fluid = nf;
  p.boundary = nb;
  const uint64_t r = real_bytes_of(m);
  const GridSort sort = m.scene.simulation.grid_sort;
  auto per = [&](const std::string& name, uint64_t bytes_each) { p.buffers.push_back({name, bytes_each * nf, true}); };
  auto fixed = [&](const std::string& name, uint64_t bytes) { p.buffers.push_back({name, bytes, false}); };
  fixed("params", sizeof(gpu::SimParamsD));
  fixed("stats", sizeof(gpu::Stats));
  for (const char* f : {"position", "velocity", "position_sorted", "velocity_sorted", "acceleration"}) per(f, 4 * r);
  per("density", r);
  per("pressure", r);
  per("id", 4);
  per("id_sorted", 4);
  per("cell_key", 4);
  p.buffers.push_back({"pairs", 8ull * next_pow2(std::max<uint32_t>(nf, 1)), true});
  p.buffers.push_back({"stats_partials", sizeof(gpu::StatsPartial) * ((nf + wg - 1) / wg + 1), true});
  fixed("cell_start", 4ull * m.cell_count);
  fixed("cell_end", 4ull * m.cell_count);
  if (sort == GridSort::counting) {
    per("cell_rank", 4);
    fixed("cell_count", 4ull * (m.cell_count + 1) * (nb > 0 ? 2 : 1));
    if (nb > 0) fixed("boundary_cell_rank", 4ull * nb);
  }
  if (m.scene.wants_field("neighbours")) per("neighbour_count", 4);
  const bool pcisph = m.scene.simulation.solver == Solver::pcisph;
  if (pcisph) {
    per("predicted_position", 4 * r);
    per("pressure_accel", 4 * r);
    fixed("pcisph_state", sizeof(gpu::PcisphState));
  }
  const bool wall_pressure = has_wall_pressure_pass(m, nb);
  if (nb > 0) {
    if (wall_pressure) {
      fixed("boundary_rest_fluid", 2 * r * nb);
      fixed("boundary_pressure", 2 * r * nb);
      fixed("boundary_pressured", 4ull * nb);  // at most
    }
    fixed("boundary_position", 2 * 4 * r * nb);  // + sorted copy
    fixed("boundary_velocity", 2 * 4 * r * nb);
    fixed("boundary_id", 2 * 4ull * nb);
    fixed("boundary_grid", 4ull * nb + 8ull * next_pow2(nb) + 8ull * m.cell_count);
    p.setup_passes = grid_passes(nb, sort);
    for (auto& s : p.setup_passes) s = "boundary " + s;
  }
  for (const auto& s : grid_passes(nf, sort)) p.setup_passes.push_back(s);
  std::vector<std::string> dynamics{"compute_density", "compute_forces", "reduce_stats", "finish_stats"};
  if (wall_pressure) dynamics.insert(dynamics.begin(), "compute_wall_pressure");
  p.setup_passes.insert(p.setup_passes.end(), dynamics.begin(), dynamics.end());
  if (pcisph)
    p.step_passes.push_back("pcisph loop x" + std::to_string(m.scene.pcisph.min_iterations) + ".." +
                            std::to_string(m.scene.pcisph.max_iterations) +
                            " [pcisph_predict, pcisph_correct_pressure, pcisph_pressure_force, pcisph_finish_error]");
  p.step_passes.push_back("integrate");
  for (const auto& s : grid_passes(nf, sort)) p.step_passes.push_back(s);
  p.step_passes.insert(p.step_passes.end(), dynamics.begin(), dynamics.end());
  return p;
}

namespace {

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

}  // namespace

Simulation::Simulation(gpu::Context& ctx, const Model& model, bool timing, const ParticleSet* given)
    : ctx_(&ctx), model_(model), real_bytes_(real_bytes_of(model)) {
  const Scene& s = model_.scene;
  cfg_.fp64 = real_bytes_ == 8;
  if (cfg_.fp64 && !ctx.info().float64)
    throw ModelError(s.source + ": error: simulation.precision = \"float64\" needs the shaderFloat64 feature, which " +
                     ctx.info().name + " lacks");
  uint32_t viscosity = gpu::VISCOSITY_NONE;
  if (model_.viscosity_pass) {
    switch (s.fluid.viscosity_model) {
      case ViscosityModel::laminar: viscosity = gpu::VISCOSITY_LAMINAR; break;
      case ViscosityModel::artificial: viscosity = gpu::VISCOSITY_ARTIFICIAL; break;
      case ViscosityModel::muller2003: viscosity = gpu::VISCOSITY_MULLER2003; break;
    }
  }
  cfg_.spec = {{gpu::SPEC_DIMENSION, uint32_t(model_.dimension)},
               {gpu::SPEC_KERNEL, uint32_t(s.simulation.kernel)},
               {gpu::SPEC_EOS, s.fluid.eos == Eos::tait ? gpu::EOS_TAIT : gpu::EOS_LINEAR},
               {gpu::SPEC_VISCOSITY, viscosity},
               {gpu::SPEC_BOUNDARY, model_.boundary_particles ? gpu::BOUNDARY_PARTICLES : gpu::BOUNDARY_REFLECT},
               {gpu::SPEC_PERIODIC, model_.periodic_mask},
               {gpu::SPEC_CLAMP_PRESSURE, model_.clamp_pressure ? 1u : 0u},
               {gpu::SPEC_SURFACE_TENSION, s.fluid.surface_tension > 0 ? 1u : 0u},
               {gpu::SPEC_SOLVER, s.simulation.solver == Solver::pcisph ? gpu::SOLVER_PCISPH : gpu::SOLVER_WCSPH}};
  pcisph_ = s.simulation.solver == Solver::pcisph;
  if (const char* b = std::getenv("VKSPH_PCISPH_BATCH")) pcisph_batch_ = uint32_t(std::max(1, std::atoi(b)));

  if (!given) {
    // Refuse a scene that cannot fit before building its particles on the host.
    double estimate = 0;
    for (const auto& b : s.fluid.boxes) {
      double v = 1;
      for (int a = 0; a < model_.dimension; ++a) v *= (b.max[a] - b.min[a]) / model_.spacing;
      estimate += v;
    }
    for (const auto& sp : s.fluid.spheres)
      estimate += (model_.dimension == 3 ? 4.19 : 3.15) * std::pow(sp.radius / model_.spacing, model_.dimension);
    if (estimate > 4e9) estimate = 4e9;
    Plan rough = make_plan(model_, static_cast<uint32_t>(estimate * 0.9), 0, ctx.workgroup_size());
    check_fits(ctx, model_, rough, "the scene (about " + std::to_string(uint64_t(estimate)) + " fluid particles)");
  }
  ParticleSet fluid = given ? *given : make_fluid(model_);
  ParticleSet boundary = make_boundary(model_);
  fluid_count_ = static_cast<uint32_t>(fluid.size());
  boundary_count_ = static_cast<uint32_t>(boundary.size());
  boundary_positions_ = boundary.position;
  plan_ = make_plan(model_, fluid_count_, boundary_count_, ctx.workgroup_size());
  check_fits(ctx, model_, plan_, "the scene (" + std::to_string(fluid_count_) + " fluid + " +
                                            std::to_string(boundary_count_) + " boundary particles)");

  const uint32_t nf = fluid_count_, r4 = 4 * real_bytes_;
  params_ = std::make_unique<Buffer>(ctx, sizeof(gpu::SimParamsD), "params");
  stats_buf_ = std::make_unique<Buffer>(ctx, sizeof(gpu::Stats), "stats");
  fluid_ = std::make_unique<ParticleBuffers>(ctx, nf, real_bytes_, "");
  acceleration_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * r4, "acceleration");
  density_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * real_bytes_, "density");
  pressure_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * real_bytes_, "pressure");
  partial_count_ = (nf + ctx.workgroup_size() - 1) / ctx.workgroup_size();
  partials_ = std::make_unique<Buffer>(ctx, sizeof(gpu::StatsPartial) * (partial_count_ + 1), "stats_partials");
  grid_ = std::make_unique<NeighbourGrid>(ctx, nf, model_.cell_count, s.simulation.grid_sort, "");
  boundary_ = std::make_unique<ParticleBuffers>(ctx, boundary_count_, real_bytes_, "boundary_");
  boundary_grid_ = std::make_unique<NeighbourGrid>(ctx, boundary_count_, model_.cell_count, s.simulation.grid_sort,
                                                   "boundary_");
  dummy_ = std::make_unique<Buffer>(ctx, 16, "unused");
  if (s.wants_field("neighbours"))
    neighbour_count_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * 4, "neighbour_count");
  if (pcisph_) {
    predicted_position_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * r4, "predicted_position");
    pressure_accel_ = std::make_unique<Buffer>(ctx, uint64_t(nf) * r4, "pressure_accel");
    solver_state_ = std::make_unique<Buffer>(ctx, sizeof(gpu::PcisphState), "pcisph_state");
  }
  wall_pressure_pass_ = has_wall_pressure_pass(model_, boundary_count_);
  if (wall_pressure_pass_) {
    boundary_rest_fluid_ = boundary_rest_fluid(model_, boundary_positions_);
    boundary_rest_fluid_buf_ = std::make_unique<Buffer>(ctx, uint64_t(boundary_count_) * 2 * real_bytes_, "boundary_rest_fluid");
    boundary_pressure_ = std::make_unique<Buffer>(ctx, uint64_t(boundary_count_) * 2 * real_bytes_, "boundary_pressure");
    for (const auto& r : boundary_rest_fluid_) pressured_count_ += r.phi > 0;
    boundary_pressured_ = std::make_unique<Buffer>(ctx, 4ull * std::max(pressured_count_, 1u), "boundary_pressured");
  }

  // The fluid set: every buffer the step's passes read or write.
  fluid_set_ = std::make_unique<gpu::Bindings>(ctx);
  bind_fluid(*fluid_set_);
  fluid_set_->bind(gpu::B_EXTRA0, *dummy_).bind(gpu::B_EXTRA1, neighbour_count_ ? *neighbour_count_ : *dummy_);
  // The boundary set: the boundary particles at the fluid slots, for their (one-off) grid build.
  boundary_set_ = std::make_unique<gpu::Bindings>(ctx);
  auto& b = *boundary_set_;
  b.bind(gpu::B_PARAMS, *params_).bind(gpu::B_POSITION, boundary_->position).bind(gpu::B_VELOCITY, boundary_->velocity)
      .bind(gpu::B_ID, boundary_->id).bind(gpu::B_POSITION_SORTED, boundary_->position_sorted)
      .bind(gpu::B_VELOCITY_SORTED, boundary_->velocity_sorted).bind(gpu::B_ID_SORTED, boundary_->id_sorted)
      .bind(gpu::B_STATS, *stats_buf_);
  boundary_grid_->bind(b);

  timing_ = timing;
  stream_ = std::make_unique<gpu::Stream>(ctx, timing);
  upload_params();
  set_clock(0, 0);
  initial_fluid_ = std::move(fluid);
}

Simulation::~Simulation() = default;

void Simulation::bind_fluid(gpu::Bindings& f) const {
  f.bind(gpu::B_PARAMS, *params_).bind(gpu::B_POSITION, fluid_->position).bind(gpu::B_VELOCITY, fluid_->velocity)
      .bind(gpu::B_ID, fluid_->id).bind(gpu::B_POSITION_SORTED, fluid_->position_sorted)
      .bind(gpu::B_VELOCITY_SORTED, fluid_->velocity_sorted).bind(gpu::B_ID_SORTED, fluid_->id_sorted)
      .bind(gpu::B_ACCELERATION, *acceleration_).bind(gpu::B_DENSITY, *density_).bind(gpu::B_PRESSURE, *pressure_)
      .bind(gpu::B_STATS, *stats_buf_).bind(gpu::B_PARTIALS, *partials_)
      .bind(gpu::B_BOUNDARY_POSITION, boundary_->position)
      .bind(gpu::B_BOUNDARY_CELL_START, boundary_grid_->cell_start())
      .bind(gpu::B_BOUNDARY_CELL_END, boundary_grid_->cell_end())
      .bind(gpu::B_PREDICTED_POSITION, predicted_position_ ? *predicted_position_ : *dummy_)
      .bind(gpu::B_PRESSURE_ACCEL, pressure_accel_ ? *pressure_accel_ : *dummy_)
      .bind(gpu::B_SOLVER_STATE, solver_state_ ? *solver_state_ : *dummy_)
      .bind(gpu::B_BOUNDARY_REST_FLUID, boundary_rest_fluid_buf_ ? *boundary_rest_fluid_buf_ : *dummy_)
      .bind(gpu::B_BOUNDARY_PRESSURE, boundary_pressure_ ? *boundary_pressure_ : *dummy_)
      .bind(gpu::B_BOUNDARY_PRESSURED, boundary_pressured_ ? *boundary_pressured_ : *dummy_);
  grid_->bind(f);
}

std::vector<std::vector<uint32_t>> Simulation::neighbour_lists(uint32_t max_per_particle) const {
  const uint32_t n = fluid_count_, K = max_per_particle;
  gpu::Buffer list(*ctx_, 4ull * K * n, "neighbour_list"), count(*ctx_, 4ull * n, "neighbour_list_count");
  gpu::Bindings set(*ctx_);
  bind_fluid(set);
  set.bind(gpu::B_EXTRA0, list).bind(gpu::B_EXTRA1, count);
  gpu::Stream s(*ctx_);
  s.begin();
  gpu::Push p{};
  p.n = n;
  p.a = K;
  s.dispatch(ctx_->pipeline("list_neighbours", cfg_.fp64, cfg_.spec), set, p, n);
  s.submit_and_wait();
  auto ids = fluid_->id.read<uint32_t>(n);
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
    p.surface_tension = s.fluid.surface_tension / (s.fluid.rest_density * std::pow(model_.smoothing_length, 3));
    p.pcisph_delta = model_.pcisph_delta;
    p.pcisph_eta = s.pcisph.max_density_error;
    p.pcisph_min_iterations = uint32_t(std::max(s.pcisph.min_iterations, 1));
    p.pcisph_max_iterations = uint32_t(std::max(s.pcisph.max_iterations, s.pcisph.min_iterations));
    p.pcisph_error_mean = s.pcisph.error == ErrorNorm::mean ? 1u : 0u;
    p.grid_dim_x = model_.grid_dims[0];
    p.grid_dim_y = model_.grid_dims[1];
    p.grid_dim_z = model_.grid_dims[2];
    p.cell_count = model_.cell_count;
    p.fluid_count = fluid_count_;
    p.boundary_count = boundary_count_;
  };
  if (cfg_.fp64) {
    gpu::SimParamsD p{};
    fill(p, [](const Vec3& v) { return gpu::Double4{v[0], v[1], v[2], 0.0}; });
    params_->upload(&p, sizeof p);
  } else {
    gpu::SimParamsF p{};
    fill(p, [](const Vec3& v) { return gpu::Float4{float(v[0]), float(v[1]), float(v[2]), 0.0f}; });
    params_->upload(&p, sizeof p);
  }
}

namespace {

// Packs reals as the run's precision (float64 or float32) for an upload.
std::vector<uint8_t> pack_reals(const std::vector<double>& v, bool fp64) {
  std::vector<uint8_t> out(v.size() * (fp64 ? 8 : 4));
  for (size_t i = 0; i < v.size(); ++i) {
    if (fp64) {
      std::memcpy(&out[i * 8], &v[i], 8);
    } else {
      float f = float(v[i]);
      std::memcpy(&out[i * 4], &f, 4);
    }
  }
  return out;
}

// Packs (x, y, z, w) as real4 of the run's precision.
std::vector<uint8_t> pack4(const std::vector<Vec3>& v, const std::vector<double>& w, bool fp64) {
  std::vector<double> q(4 * v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    for (int c = 0; c < 3; ++c) q[4 * i + c] = v[i][c];
    q[4 * i + 3] = w.empty() ? 0.0 : w[i];
  }
  return pack_reals(q, fp64);
}

}  // namespace

void Simulation::set_state(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                           const std::vector<uint32_t>& ids, const std::vector<uint8_t>& active) {
  std::vector<double> w(position.size(), 1.0);
  for (size_t i = 0; i < active.size(); ++i) w[i] = active[i] ? 1.0 : 0.0;
  auto pos = pack4(position, w, cfg_.fp64);
  auto vel = pack4(velocity, {}, cfg_.fp64);
  fluid_->position.upload(pos.data(), pos.size());
  fluid_->velocity.upload(vel.data(), vel.size());
  fluid_->id.upload(ids.data(), ids.size() * 4);

  // Boundary particles are static: their grid is built with the first dynamics.
  if (boundary_count_ > 0) {
    auto bpos = pack4(boundary_positions_, std::vector<double>(boundary_count_, 1.0), cfg_.fp64);
    boundary_->position.upload(bpos.data(), bpos.size());
    std::vector<uint32_t> bid(boundary_count_);
    for (uint32_t i = 0; i < boundary_count_; ++i) bid[i] = i;
    boundary_->id.upload(bid.data(), bid.size() * 4);
  }
  stream_->set_timing(false);  // setup is not a step
  stream_->begin();
  if (boundary_count_ > 0) {
    stream_->fill(boundary_->velocity, 0);
    boundary_grid_->record_build(*stream_, *boundary_set_, cfg_, *boundary_, 4 * real_bytes_);
    if (wall_pressure_pass_) {
      // (phi_b, head_b) in the boundary grid's sorted order (the sort is only known on the device)
      stream_->submit_and_wait();
      auto order = boundary_->id.read<uint32_t>(boundary_count_);
      std::vector<double> rest(2ull * boundary_count_), start(2ull * boundary_count_);
      std::vector<uint32_t> pressured;
      for (uint32_t k = 0; k < boundary_count_; ++k) {
        const WallRestFluid& w = boundary_rest_fluid_[order[k]];
        rest[2 * k] = w.phi, rest[2 * k + 1] = w.head;
        start[2 * k] = model_.scene.fluid.rest_density, start[2 * k + 1] = 0.0;  // (rho_b, p_b / rho_b^2)
        if (w.phi > 0) pressured.push_back(k);
      }
      auto rest_bytes = pack_reals(rest, cfg_.fp64), start_bytes = pack_reals(start, cfg_.fp64);
      boundary_rest_fluid_buf_->upload(rest_bytes.data(), rest_bytes.size());
      boundary_pressure_->upload(start_bytes.data(), start_bytes.size());
      if (!pressured.empty()) boundary_pressured_->upload(pressured.data(), pressured.size() * 4);
      stream_->begin();
    }
  } else {
    stream_->fill(boundary_grid_->cell_start(), gpu::CELL_EMPTY);
  }
  record_clear_stats(*stream_);
  if (pcisph_) stream_->fill(*pressure_accel_, 0);
  record_dynamics(*stream_, gpu::FLAG_EOS_PRESSURE);
  stream_->submit_and_wait();
  read_stats();
  pressure_sort_stale_ = false;
}

void Simulation::initialize() {
  std::vector<uint32_t> ids(fluid_count_);
  for (uint32_t i = 0; i < fluid_count_; ++i) ids[i] = i;
  set_state(initial_fluid_.position, initial_fluid_.velocity, ids, {});
  set_clock(0, 0);
}

void Simulation::record_clear_stats(gpu::Stream& s) {
  s.fill(*stats_buf_, 0);
  s.fill(*stats_buf_, gpu::NO_PARTICLE, offsetof(gpu::Stats, bad_id), 4);
}

void Simulation::record_dynamics(gpu::Stream& s, uint32_t flags) {
  gpu::Push p{};
  p.n = fluid_count_;
  p.flags = flags;
  grid_->record_build(s, *fluid_set_, cfg_, *fluid_, 4 * real_bytes_);
  if (wall_pressure_pass_) {
    gpu::Push w = p;
    w.n = pressured_count_;
    if (pressured_count_ > 0)
      s.dispatch(ctx_->pipeline("compute_wall_pressure", cfg_.fp64, cfg_.spec), *fluid_set_, w, pressured_count_);
  }
  s.dispatch(ctx_->pipeline("compute_density", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
  s.dispatch(ctx_->pipeline("compute_forces", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
  s.dispatch(ctx_->pipeline("reduce_stats", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
  gpu::Push q{};
  q.n = partial_count_;
  s.dispatch_groups(ctx_->pipeline("finish_stats", cfg_.fp64, cfg_.spec), *fluid_set_, q, 1);
}

void Simulation::step(double dt) {
  gpu::Push p{};
  p.n = fluid_count_;
  p.dt = static_cast<float>(dt);
  uint64_t bits;
  std::memcpy(&bits, &dt, 8);
  p.dt_lo = static_cast<uint32_t>(bits);
  p.dt_hi = static_cast<uint32_t>(bits >> 32);
  bool timed = timing_ && steps_ % 8 == 0;
  stream_->set_timing(timed);
  timed_steps_ += timed;
  stream_->begin();
  record_clear_stats(*stream_);
  if (pcisph_) run_pcisph_loop(p);
  stream_->dispatch(ctx_->pipeline("integrate", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
  record_dynamics(*stream_);
  stream_->submit_and_wait();
  read_stats();
  if (pcisph_) {
    stats_.iterations = int(pcisph_state_.iterations);
    stats_.pcisph_max_error = pcisph_max_error_;
    stats_.pcisph_mean_error = pcisph_state_.mean_error;
    double err = model_.scene.pcisph.error == ErrorNorm::mean ? stats_.pcisph_mean_error : stats_.pcisph_max_error;
    stats_.pcisph_failed = err > model_.scene.pcisph.max_density_error;
    pressure_sort_stale_ = true;
  }
  time_ += dt;
  ++steps_;
}

// Solenthaler & Pajarola 2009, Alg. 1, on the positions of time t: from p = 0, repeat {predict
// x*, v* -> predicted density and pressure update -> pressure acceleration -> exit test} in batches
// recorded into the step's command buffer; the exit test runs on the device (iterations past
// convergence return at once), the host reads the loop state between batches.
void Simulation::run_pcisph_loop(const gpu::Push& p) {
  const auto& pc = model_.scene.pcisph;
  const uint32_t max_it = uint32_t(std::max(pc.max_iterations, pc.min_iterations));
  stream_->fill(*pressure_, 0);
  stream_->fill(*pressure_accel_, 0);
  stream_->fill(*solver_state_, 0);
  uint32_t recorded = 0, batch = uint32_t(std::max(pc.min_iterations, 1)) + 1;
  gpu::Push q{};
  q.n = partial_count_;
  while (true) {
    for (uint32_t k = 0; k < batch && recorded < max_it; ++k, ++recorded) {
      stream_->dispatch(ctx_->pipeline("pcisph_predict", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
      stream_->dispatch(ctx_->pipeline("pcisph_correct_pressure", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
      stream_->dispatch(ctx_->pipeline("pcisph_pressure_force", cfg_.fp64, cfg_.spec), *fluid_set_, p, fluid_count_);
      stream_->dispatch_groups(ctx_->pipeline("pcisph_finish_error", cfg_.fp64, cfg_.spec), *fluid_set_, q, 1);
    }
    stream_->submit_and_wait();
    solver_state_->download(&pcisph_state_, sizeof pcisph_state_);
    stream_->begin();
    if (pcisph_state_.converged || recorded >= max_it) break;
    batch = pcisph_batch_;
  }
  std::memcpy(&pcisph_max_error_, &pcisph_state_.max_error_bits, 4);
}

void Simulation::read_stats() {
  gpu::Stats st;
  stats_buf_->download(&st, sizeof st);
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
  stats_.lost = fluid_count_ - st.active_count;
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
  if (s.simulation.solver == Solver::wcsph) consider(cfl * h / model_.speed_of_sound, "acoustic");
  return c;
}

template <class R>
std::vector<R> Simulation::read_reals(const Buffer& b, uint32_t comps) const {
  return b.read<R>(uint64_t(fluid_count_) * comps);
}

io::Frame Simulation::frame(uint64_t index) const {
  const uint32_t n = fluid_count_;
  io::Frame fr;
  fr.index = index;
  fr.time = time_;
  fr.float64 = cfg_.fp64;
  auto ids = fluid_->id.read<uint32_t>(n);
  auto get = [&](const Buffer& b, uint32_t comps) {
    std::vector<double> v(uint64_t(n) * comps);
    if (cfg_.fp64) {
      auto r = b.read<double>(uint64_t(n) * comps);
      std::copy(r.begin(), r.end(), v.begin());
    } else {
      auto r = b.read<float>(uint64_t(n) * comps);
      std::copy(r.begin(), r.end(), v.begin());
    }
    return v;
  };
  auto pos = get(fluid_->position, 4), vel = get(fluid_->velocity, 4);
  auto rho = get(*density_, 1), p = get(*pressure_, 1);
  if (pressure_sort_stale_) {
    // PCISPH pressures are in the order before the step's re-sort: follow the sort's pairs
    auto pairs = grid_->pairs().read<uint32_t>(2ull * n);
    std::vector<double> q(n);
    for (uint32_t i = 0; i < n; ++i) q[i] = p[pairs[2ull * i + 1]];
    p.swap(q);
  }
  // Output is in stable-id order (ids are a permutation of 0..n-1).
  std::vector<uint32_t> where(n);
  for (uint32_t i = 0; i < n; ++i) where[ids[i]] = i;
  auto vec3_array = [&](const std::string& name, const std::vector<double>& src) {
    io::PointArray a{name, 3, io::PointArray::Type::real, {}, {}};
    a.real.resize(3ull * n);
    for (uint32_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) a.real[3ull * k + c] = src[4ull * where[k] + c];
    return a;
  };
  auto scalar_array = [&](const std::string& name, const std::vector<double>& src) {
    io::PointArray a{name, 1, io::PointArray::Type::real, {}, {}};
    a.real.resize(n);
    for (uint32_t k = 0; k < n; ++k) a.real[k] = src[where[k]];
    return a;
  };
  fr.points.resize(3ull * n);
  for (uint32_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) fr.points[3ull * k + c] = pos[4ull * where[k] + c];
  io::PointArray id{"id", 1, io::PointArray::Type::int64, {}, {}};
  id.integer.resize(n);
  for (uint32_t k = 0; k < n; ++k) id.integer[k] = k;
  fr.arrays.push_back(std::move(id));
  fr.arrays.push_back(vec3_array("velocity", vel));
  fr.arrays.push_back(scalar_array("density", rho));
  fr.arrays.push_back(scalar_array("pressure", p));
  const Scene& s = model_.scene;
  for (const auto& field : s.output.fields) {
    if (field == "acceleration") {
      fr.arrays.push_back(vec3_array("acceleration", get(*acceleration_, 4)));
    } else if (field == "density_error") {
      std::vector<double> e(n);
      for (uint32_t i = 0; i < n; ++i) e[i] = rho[i] / s.fluid.rest_density - 1.0;
      fr.arrays.push_back(scalar_array("density_error", e));
    } else if (field == "active") {
      io::PointArray a{"active", 1, io::PointArray::Type::uint8, {}, {}};
      a.integer.resize(n);
      for (uint32_t k = 0; k < n; ++k) a.integer[k] = pos[4ull * where[k] + 3] != 0.0 ? 1 : 0;
      fr.arrays.push_back(std::move(a));
    } else if (field == "neighbours") {
      gpu::Stream s2(*ctx_);
      s2.begin();
      gpu::Push q{};
      q.n = n;
      q.a = 0;  // counts only
      s2.dispatch(ctx_->pipeline("list_neighbours", cfg_.fp64, cfg_.spec), *fluid_set_, q, n);
      s2.submit_and_wait();
      auto cnt = neighbour_count_->read<uint32_t>(n);
      io::PointArray a{"neighbours", 1, io::PointArray::Type::int32, {}, {}};
      a.integer.resize(n);
      for (uint32_t k = 0; k < n; ++k) a.integer[k] = cnt[where[k]];
      fr.arrays.push_back(std::move(a));
    }
  }
  return fr;
}

io::Frame Simulation::boundary_frame() const {
  io::Frame fr;
  fr.float64 = cfg_.fp64;
  for (const auto& p : boundary_positions_) fr.points.insert(fr.points.end(), p.begin(), p.end());
  io::PointArray id{"id", 1, io::PointArray::Type::int64, {}, {}};
  for (size_t i = 0; i < boundary_positions_.size(); ++i) id.integer.push_back(int64_t(i));
  fr.arrays.push_back(std::move(id));
  return fr;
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

std::vector<uint8_t> Simulation::raw_state(const std::string& which) const {
  const Buffer& b = which == "position" ? fluid_->position : which == "velocity" ? fluid_->velocity : fluid_->id;
  uint64_t bytes = which == "id" ? 4ull * fluid_count_ : uint64_t(fluid_count_) * 4 * real_bytes_;
  return b.read<uint8_t>(bytes);
}

void Simulation::restore_raw_state(const std::vector<uint8_t>& position, const std::vector<uint8_t>& velocity,
                                   const std::vector<uint8_t>& id) {
  uint64_t r4 = uint64_t(fluid_count_) * 4 * real_bytes_;
  if (position.size() != r4 || velocity.size() != r4 || id.size() != 4ull * fluid_count_)
    throw std::runtime_error("checkpoint does not match the scene's particle count or precision");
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
  set_state(pos, vel, ids, active);
}

const std::map<std::string, double>& Simulation::pass_ms() const { return stream_->pass_ms(); }

std::map<std::string, double> Simulation::pass_ms_per_step() const {
  std::map<std::string, double> out;
  if (timed_steps_ == 0) return out;
  for (const auto& [k, v] : stream_->pass_ms()) out[k] = v / double(timed_steps_);
  return out;
}

}  // namespace vksph
