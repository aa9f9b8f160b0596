#include "engine/surface/surface.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "engine/grid.h"
#include "engine/gpu/primitives.h"
#include "engine/surface/case_table.h"

namespace vksph::surface {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

constexpr int B = int(gpu::SURFACE_BRICK);

// 21 bits per axis (brick coordinates are >= 0 by construction of the origin).
uint64_t brick_key(int64_t x, int64_t y, int64_t z) { return uint64_t(x) | (uint64_t(y) << 21) | (uint64_t(z) << 42); }

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

void finish_band(Band& band, std::vector<uint64_t>& keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // (z, y, x) order = key order
  band.bricks.resize(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    uint64_t k = keys[i];
    band.bricks[i] = {int32_t(k & 0x1FFFFF), int32_t((k >> 21) & 0x1FFFFF), int32_t(k >> 42), 0};
  }
  band.neighbours.assign(keys.size() * 27, gpu::SURFACE_NO_BRICK);
  for (size_t i = 0; i < keys.size(); ++i) {
    auto [x, y, z, w] = band.bricks[i];
    (void)w;
    for (int o = 0; o < 27; ++o) {
      int64_t nx = x + o % 3 - 1, ny = y + (o / 3) % 3 - 1, nz = z + o / 9 - 1;
      if (nx < 0 || ny < 0 || nz < 0) continue;
      uint64_t k = brick_key(nx, ny, nz);
      auto it = std::lower_bound(keys.begin(), keys.end(), k);
      if (it != keys.end() && *it == k) band.neighbours[i * 27 + o] = uint32_t(it - keys.begin());
    }
  }
}

}  // namespace

void validate(const Parameters& p) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(std::string(what) + " must be > 0 (got " + std::to_string(v) + ")");
  };
  positive(p.spacing, "spacing");
  positive(p.support, "support");
  positive(p.cell, "cell");
  positive(p.iso, "iso");
  if (p.kernel == Kernel::anisotropic) {
    const Anisotropy& a = p.anisotropy;
    positive(a.radius, "anisotropic radius");
    positive(a.ks, "k_s");
    positive(a.kn, "k_n");
    positive(a.max_axis, "anisotropic max axis");
    if (!(a.kr >= 1) || !std::isfinite(a.kr)) throw std::invalid_argument("k_r must be >= 1 (got " + std::to_string(a.kr) + ")");
    if (!(a.lambda >= 0 && a.lambda <= 1))
      throw std::invalid_argument("centre-smoothing must be in [0, 1] (got " + std::to_string(a.lambda) + ")");
  }
}

Kernel kernel_from_name(const std::string& name) {
  if (name == "isotropic") return Kernel::isotropic;
  if (name == "anisotropic") return Kernel::anisotropic;
  throw std::invalid_argument("kernel must be isotropic or anisotropic (got '" + name + "')");
}

const char* kernel_name(Kernel k) { return k == Kernel::anisotropic ? "anisotropic" : "isotropic"; }

std::array<double, 3> band_origin(std::span<const double> pts, double margin, double cell) {
  std::array<double, 3> lo{}, origin{};
  const size_t n = pts.size() / 3;
  if (n == 0) return origin;
  for (int a = 0; a < 3; ++a) lo[a] = pts[a];
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      double v = pts[3 * i + a];
      if (!std::isfinite(v)) throw std::invalid_argument("particle " + std::to_string(i) + " has a non-finite position");
      lo[a] = std::min(lo[a], v);
    }
  // on the cell lattice, two cells below the lowest support
  for (int a = 0; a < 3; ++a) origin[a] = cell * std::floor((lo[a] - margin) / cell - 2.0);
  return origin;
}

Band build_band(std::span<const double> pts, double r, double cell) {
  return build_band(pts, r, cell, band_origin(pts, r, cell));
}

Band build_band(std::span<const double> pts, double r, double cell, std::array<double, 3> origin) {
  Band band;
  band.cell = cell;
  const size_t n = pts.size() / 3;
  if (n == 0) return band;
  band.origin = origin;
  std::array<double, 3> hi{};
  for (int a = 0; a < 3; ++a) hi[a] = pts[a];
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) hi[a] = std::max(hi[a], pts[3 * i + a]);
  const double brick_edge = cell * B;
  for (int a = 0; a < 3; ++a)
    if ((hi[a] + r - band.origin[a]) / brick_edge > double(1 << 20))
      throw std::invalid_argument("the particles span " + std::to_string(hi[a] - band.origin[a]) +
                                  " m, more than 2^23 marching-cubes cells on one axis: raise the cell size");
  // particles' boxes per brick they lie in
  struct Box { double lo[3], hi[3]; };
  std::unordered_map<uint64_t, Box> occupied;
  occupied.reserve(n / 32 + 16);
  for (size_t i = 0; i < n; ++i) {
    const double* x = &pts[3 * i];
    int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = int64_t(std::floor((x[a] - band.origin[a]) / brick_edge));
    auto [it, fresh] = occupied.try_emplace(brick_key(c[0], c[1], c[2]));
    Box& b = it->second;
    for (int a = 0; a < 3; ++a) {
      if (fresh || x[a] < b.lo[a]) b.lo[a] = x[a];
      if (fresh || x[a] > b.hi[a]) b.hi[a] = x[a];
    }
  }
  // every brick holding a point within r of a box, or the point just below one
  std::vector<uint64_t> keys;
  keys.reserve(occupied.size() * 8);
  for (const auto& [k, b] : occupied) {
    int64_t blo[3], bhi[3];
    for (int a = 0; a < 3; ++a) {
      int64_t plo = int64_t(std::ceil((b.lo[a] - r - band.origin[a]) / cell)) - 1;
      int64_t phi = int64_t(std::floor((b.hi[a] + r - band.origin[a]) / cell));
      blo[a] = floor_div(std::max<int64_t>(plo, 0), B);
      bhi[a] = floor_div(phi, B);
    }
    for (int64_t z = blo[2]; z <= bhi[2]; ++z)
      for (int64_t y = blo[1]; y <= bhi[1]; ++y)
        for (int64_t x = blo[0]; x <= bhi[0]; ++x) keys.push_back(brick_key(x, y, z));
  }
  finish_band(band, keys);
  return band;
}

Band dense_band(std::array<uint32_t, 3> dims, std::array<double, 3> origin, double cell) {
  Band band;
  band.origin = origin;
  band.cell = cell;
  std::vector<uint64_t> keys;
  for (uint32_t z = 0; z < (dims[2] + B - 1) / B; ++z)
    for (uint32_t y = 0; y < (dims[1] + B - 1) / B; ++y)
      for (uint32_t x = 0; x < (dims[0] + B - 1) / B; ++x) keys.push_back(brick_key(x, y, z));
  finish_band(band, keys);
  return band;
}

// run()'s buffers by name, each at least as large as the last call asked; the grid and the scan,
// which bind their buffers when built, are rebuilt when their sizes change.
struct Reconstructor::Workspace {
  gpu::Context* ctx;
  uint64_t* allocations;
  std::map<std::string, gpu::Buffer> buffers;
  std::unique_ptr<NeighbourGrid> grid;
  uint32_t grid_count = 0, grid_cells = 0;
  std::unique_ptr<gpu::ExclusiveScan> scan;
  uint64_t scan_n = 0;

  // The buffer called name with room for bytes; true in *grown when it was (re)allocated.
  gpu::Buffer& at_least(const std::string& name, uint64_t bytes, bool* grown = nullptr) {
    auto it = buffers.find(name);
    bool fits = it != buffers.end() && it->second.size() >= bytes;
    if (grown) *grown = !fits;
    if (fits) return it->second;
    // a quarter more, so a slowly growing series does not allocate every frame
    gpu::Buffer b(*ctx, bytes + bytes / 4, "surface_" + name);
    ++*allocations;
    if (it == buffers.end()) return buffers.emplace(name, std::move(b)).first->second;
    it->second = std::move(b);
    return it->second;
  }
  NeighbourGrid& grid_for(uint32_t count, uint32_t cells) {
    if (!grid || grid_count != count || grid_cells != cells) {
      grid.reset();
      grid = std::make_unique<NeighbourGrid>(*ctx, count, cells, GridSort::counting, "surface_");
      grid_count = count;
      grid_cells = cells;
      ++*allocations;
    }
    return *grid;
  }
  gpu::ExclusiveScan& scan_for(const gpu::Buffer& data, bool data_grown, uint64_t n) {
    if (!scan || data_grown || scan_n < n) {
      scan.reset();
      scan = std::make_unique<gpu::ExclusiveScan>(*ctx, data, data.size() / 4);
      scan_n = data.size() / 4;
      ++*allocations;
    }
    return *scan;
  }
};

Reconstructor::Reconstructor(gpu::Context& ctx, Parameters p) : ctx_(&ctx), p_(p) {
  validate(p_);
  const auto& t = case_table();
  table_ = std::make_unique<gpu::Buffer>(ctx, t.packed.size() * 4, "surface_case_table");
  table_->write(std::span<const uint32_t>(t.packed));
  // compile every pass now, so reconstruct() times only the work
  auto t0 = Clock::now();
  for (const char* pass : {"surface_hash_particles", "count_cells", "scan_blocks", "scan_block_sums",
                           "add_block_offsets", "scatter_cells", "rank_cells", "find_cell_ranges",
                           "surface_reorder_particles", "surface_compute_field", "surface_classify_cells",
                           "surface_list_sources", "surface_emit_vertices",
                           "surface_emit_triangles", "surface_compute_anisotropy",
                           "surface_compute_anisotropic_field"})
    ctx.pipeline(pass);
  pipeline_ms_ = ms_since(t0);
  ws_ = std::make_unique<Workspace>();
  ws_->ctx = &ctx;
  ws_->allocations = &allocations_;
}

Reconstructor::~Reconstructor() = default;

std::vector<float> Reconstructor::last_field() const {
  auto it = ws_->buffers.find("field");
  if (it == ws_->buffers.end() || band_.bricks.empty()) return {};
  return it->second.read<float>(band_.points());
}

Mesh Reconstructor::reconstruct(std::span<const double> points, std::span<const double> velocity) {
  auto t0 = Clock::now();
  stats_ = {};
  kernels_ = {};
  const bool aniso = p_.kernel == Kernel::anisotropic;
  // anisotropic: the band waits for the kernels' reach (run)
  if (!aniso) {
    band_ = build_band(points, p_.support * p_.spacing, p_.cell * p_.spacing);
    stats_.band_ms = ms_since(t0);
  } else {
    band_ = Band{};
    band_.cell = p_.cell * p_.spacing;
  }
  Mesh m = run(points, p_.velocity ? velocity : std::span<const double>{}, nullptr, p_.iso);
  stats_.total_ms = ms_since(t0);
  return m;
}

Mesh Reconstructor::contour(std::array<uint32_t, 3> dims, std::array<double, 3> origin, double cell,
                            std::span<const float> values, double iso) {
  if (values.size() != size_t(dims[0]) * dims[1] * dims[2])
    throw std::invalid_argument("contour: values do not match dims");
  auto t0 = Clock::now();
  stats_ = {};
  band_ = dense_band(dims, origin, cell);
  std::vector<float> field(band_.points(), -std::numeric_limits<float>::max());
  for (size_t b = 0; b < band_.bricks.size(); ++b)
    for (uint32_t l = 0; l < 512; ++l) {
      uint32_t x = band_.bricks[b][0] * B + (l & 7), y = band_.bricks[b][1] * B + ((l >> 3) & 7),
               z = band_.bricks[b][2] * B + (l >> 6);
      if (x < dims[0] && y < dims[1] && z < dims[2]) field[b * 512 + l] = values[x + dims[0] * (y + size_t(dims[1]) * z)];
    }
  Mesh m = run({}, {}, &field, iso);
  stats_.total_ms = ms_since(t0);
  return m;
}

Mesh Reconstructor::run(std::span<const double> points, std::span<const double> velocity,
                        const std::vector<float>* host_field, double iso) {
  Mesh mesh;
  const uint32_t n = uint32_t(points.size() / 3);
  const bool aniso = !host_field && p_.kernel == Kernel::anisotropic;
  stats_.particles = n;
  if (aniso && n > 0) {
    // the band's origin below every kernel: reach <= max_axis support, shift <= lambda r_c
    const double r = p_.support * p_.spacing, rc = p_.anisotropy.radius * r;
    band_.origin = band_origin(points, p_.anisotropy.max_axis * r + p_.anisotropy.lambda * rc, band_.cell);
  }
  if (band_.bricks.empty() && !(aniso && n > 0)) return mesh;
  const bool with_velocity = !velocity.empty();
  if (with_velocity && velocity.size() != points.size())
    throw std::invalid_argument("surface: velocity has " + std::to_string(velocity.size() / 3) + " entries for " +
                                std::to_string(n) + " particles");
  gpu::Context& ctx = *ctx_;
  // neighbour cells (edge = support): keyed by their index in the particles' box when it has at
  // most max(4 N, 4096) cells (compact fluid: rows of cells are ranges of the sorted particles),
  // else by that index modulo a table of max(N, 1024) (a splash across a big box; glsl/surface.glsl)
  const double r_m = p_.support * p_.spacing;
  const double hash_cell = r_m;
  std::array<uint64_t, 3> hash_dims{1, 1, 1};
  if (n > 0) {
    std::array<double, 3> hi{points[0], points[1], points[2]};
    for (uint32_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) hi[a] = std::max(hi[a], points[3 * i + a]);
    for (int a = 0; a < 3; ++a) hash_dims[a] = uint64_t(std::floor((hi[a] - band_.origin[a]) / hash_cell)) + 3;
  }
  const uint64_t box_cells = hash_dims[0] * hash_dims[1] * hash_dims[2];
  const bool box_keys = n > 0 && box_cells <= std::max<uint64_t>(4ull * n, 4096);
  const uint32_t hash_size = n == 0 ? 1 : box_keys ? uint32_t(box_cells) : std::max<uint32_t>(n, 1024);

  // constants (brick_count follows the band)
  gpu::SurfaceParams sp{};
  sp.origin = {float(band_.origin[0]), float(band_.origin[1]), float(band_.origin[2]), 0.f};
  const double r = p_.support * p_.spacing;
  sp.cell_size = float(band_.cell);
  sp.support = float(r);
  sp.iso = float(iso);
  sp.kernel_norm = float(8.0 / (M_PI * r * r * r));
  sp.kernel_grad_norm = float(8.0 / (M_PI * r * r * r) * 2.0 / r);
  sp.volume = float(p_.spacing * p_.spacing * p_.spacing);
  sp.particle_count = n;
  sp.hash_size = hash_size;
  sp.flags = (with_velocity ? gpu::SURFACE_VELOCITY : 0u) | (aniso ? gpu::SURFACE_ANISOTROPIC : 0u) |
             (box_keys ? gpu::SURFACE_BOX_CELLS : 0u);
  // wrapped to 32 bits like the shader's arithmetic (only the key's spread matters there)
  sp.hash_dim_x = uint32_t(hash_dims[0]);
  sp.hash_dim_y = uint32_t(hash_dims[1]);
  sp.hash_dim_z = uint32_t(hash_dims[2]);
  sp.hash_cell = float(hash_cell);
  const Anisotropy& an = p_.anisotropy;
  sp.aniso_radius = float(an.radius * r);
  sp.aniso_lambda = float(an.lambda);
  sp.aniso_kr = float(an.kr);
  sp.aniso_ks = float(an.ks / kFullNeighbourhoodVariance);
  sp.aniso_kn = float(an.kn);
  sp.aniso_max_axis = float(an.max_axis);
  sp.aniso_min_neighbours = an.min_neighbours;
  sp.reach = float(r);
  Workspace& ws = *ws_;
  gpu::Buffer& params = ws.at_least("params", sizeof(sp));
  params.upload(&sp, sizeof(sp));

  // particles (float32 on the device)
  std::vector<float> pos4(size_t(n) * 4, 0.f), vel4(with_velocity ? size_t(n) * 4 : 4, 0.f);
  for (uint32_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      pos4[4 * i + a] = float(points[3 * i + a]);
      if (with_velocity) vel4[4 * i + a] = float(velocity[3 * i + a]);
    }
  const uint32_t nbuf = std::max<uint32_t>(n, 1);
  gpu::Buffer& position = ws.at_least("position", std::max<size_t>(pos4.size(), 4) * 4);
  gpu::Buffer& position_sorted = ws.at_least("position_sorted", std::max<size_t>(pos4.size(), 4) * 4);
  gpu::Buffer& vel = ws.at_least("velocity", vel4.size() * 4);
  gpu::Buffer& vel_sorted = ws.at_least("velocity_sorted", vel4.size() * 4);
  if (n > 0) position.write(std::span<const float>(pos4));
  if (with_velocity) vel.write(std::span<const float>(vel4));
  NeighbourGrid& grid = ws.grid_for(nbuf, hash_size);
  // anisotropic kernels (a vec4 placeholder each when isotropic: the vertex pass binds them)
  gpu::Buffer& centres = ws.at_least("centres", aniso ? uint64_t(nbuf) * 16 : 16);
  gpu::Buffer& shapes = ws.at_least("anisotropy", aniso ? uint64_t(nbuf) * 32 : 32);
  gpu::Buffer& reach = ws.at_least("reach", 16);

  gpu::Bindings set(ctx);
  set.bind(gpu::B_PARAMS, params).bind(gpu::B_POSITION, position).bind(gpu::B_VELOCITY, vel)
      .bind(gpu::B_POSITION_SORTED, position_sorted).bind(gpu::B_VELOCITY_SORTED, vel_sorted)
      .bind(gpu::B_SURFACE_CENTRES, centres).bind(gpu::B_SURFACE_ANISOTROPY, shapes).bind(gpu::B_SURFACE_REACH, reach);
  grid.bind(set);

  gpu::Stream s(ctx, timing_);
  gpu::StepPush pc{};
  auto t1 = Clock::now();
  s.begin();
  if (n > 0) {
    // neighbour grid: key -> counting sort (its offsets are the box keys' cell ranges) -> hashed
    // cells' ranges -> reorder
    pc.n = n;
    s.dispatch(ctx.pipeline("surface_hash_particles"), set, pc, n);
    grid.record_sort(s, set);
    if (!box_keys) {
      s.fill(grid.cell_start(), gpu::CELL_EMPTY);
      s.dispatch(ctx.pipeline("find_cell_ranges"), set, pc, n);
    }
    s.dispatch(ctx.pipeline("surface_reorder_particles"), set, pc, n);
  }
  if (aniso) {
    // kernel shapes, then the band covering their reach (host)
    s.fill(reach, 0u);
    s.dispatch(ctx.pipeline("surface_compute_anisotropy"), set, pc, n);
    s.submit_and_wait();
    uint32_t bits = reach.read<uint32_t>(1)[0];
    float R = 0;
    std::memcpy(&R, &bits, 4);
    stats_.gpu_anisotropy_ms = ms_since(t1);
    if (keep_kernels_) {
      auto pairs = grid.pairs().read<uint32_t>(uint64_t(n) * 2);
      auto c = centres.read<float>(uint64_t(n) * 4), g = shapes.read<float>(uint64_t(n) * 8);
      kernels_.centres.assign(size_t(n) * 4, 0.f);
      kernels_.g.assign(size_t(n) * 8, 0.f);
      for (uint32_t i = 0; i < n; ++i) {
        uint32_t src = pairs[2 * i + 1];
        std::copy_n(&c[4 * size_t(i)], 4, &kernels_.centres[4 * size_t(src)]);
        std::copy_n(&g[8 * size_t(i)], 8, &kernels_.g[8 * size_t(src)]);
      }
    }
    auto tb = Clock::now();
    // rounded up so float32 distances at the reach stay inside
    const double radius = double(R) * (1 + 1e-5);
    band_ = build_band(points, radius, band_.cell, band_.origin);
    stats_.band_ms = ms_since(tb);
    sp.reach = float(radius);
  } else {
    s.submit_and_wait();
  }
  // the band's buffers are bound below, after the host built the band
  s.begin();
  stats_.reach = sp.reach;
  stats_.bricks = band_.bricks.size();
  stats_.points = band_.points();
  if (band_.points() > std::numeric_limits<uint32_t>::max() / 2)
    throw std::runtime_error("surface: the band has " + std::to_string(band_.points()) +
                             " grid points, more than one pass can index: raise the cell size");
  const uint32_t npts = uint32_t(band_.points());
  sp.brick_count = uint32_t(band_.bricks.size());
  params.upload(&sp, sizeof(sp));

  // band
  gpu::Buffer& bricks = ws.at_least("brick_coord", band_.bricks.size() * 16);
  bricks.upload(band_.bricks.data(), band_.bricks.size() * 16);
  gpu::Buffer& nbrs = ws.at_least("brick_neighbours", band_.neighbours.size() * 4);
  nbrs.write(std::span<const uint32_t>(band_.neighbours));
  gpu::Buffer& field = ws.at_least("field", uint64_t(npts) * 4);
  gpu::Buffer& info = ws.at_least("cell_info", uint64_t(npts) * 4);
  gpu::Buffer& vert_offset = ws.at_least("vert_offset", uint64_t(npts) * 4);
  gpu::Buffer& tri_offset = ws.at_least("tri_offset", uint64_t(npts) * 4);
  const uint32_t nb = uint32_t(band_.bricks.size());
  bool totals_grown = false;
  gpu::Buffer& brick_totals = ws.at_least("brick_totals", uint64_t(nb) * 8, &totals_grown);
  const gpu::ExclusiveScan& brick_scan = ws.scan_for(brick_totals, totals_grown, 2ull * nb);
  if (host_field) field.write(std::span<const float>(*host_field));
  set.bind(gpu::B_SURFACE_BRICK_COORD, bricks).bind(gpu::B_SURFACE_BRICK_NEIGHBOURS, nbrs)
      .bind(gpu::B_SURFACE_FIELD, field).bind(gpu::B_SURFACE_CELL_INFO, info)
      .bind(gpu::B_SURFACE_VERT_OFFSET, vert_offset).bind(gpu::B_SURFACE_TRI_OFFSET, tri_offset)
      .bind(gpu::B_SURFACE_TABLE, *table_).bind(gpu::B_SURFACE_BRICK_TOTALS, brick_totals);

  auto t2 = Clock::now();
  pc = {};
  pc.n = npts;
  if (!host_field) {
    gpu::StepPush pr{};
    if (aniso) {
      pr.n = npts / gpu::SURFACE_BRICK;  // rows of 8 points
      s.dispatch(ctx.pipeline("surface_compute_anisotropic_field"), set, pr, pr.n);
    } else {
      pr.n = nb * gpu::SURFACE_FIELD_TILES;  // tiles of 4 x 4 x 2 points
      s.dispatch(ctx.pipeline("surface_compute_field"), set, pr, pr.n);
    }
  }
  // cases and counts -> offsets inside each brick (vertex totals, then triangle totals), then over the bricks
  gpu::StepPush pb{};
  pb.n = nb;
  s.dispatch(ctx.pipeline("surface_classify_cells"), set, pb, nb);
  brick_scan.record(s, 2 * nb);
  s.submit_and_wait();
  const uint32_t nv = brick_totals.read<uint32_t>(1, uint64_t(nb) * 4)[0];
  const uint32_t nt = brick_scan.blocks().read<uint32_t>(1, uint64_t(brick_scan.block_count(2 * nb)) * 4)[0] - nv;
  stats_.gpu_field_ms = ms_since(aniso ? t2 : t1);
  stats_.vertices = nv;
  stats_.triangles = nt;
  if (nt == 0 && nv == 0) return mesh;

  auto t3 = Clock::now();
  gpu::Buffer& verts = ws.at_least("vertices", uint64_t(nv) * 16);
  gpu::Buffer& normals = ws.at_least("normals", uint64_t(nv) * 16);
  gpu::Buffer& vvel = ws.at_least("vertex_velocity", with_velocity ? uint64_t(nv) * 16 : 16);
  gpu::Buffer& tris = ws.at_least("triangles", uint64_t(nt) * 12);
  gpu::Buffer& source = ws.at_least("vertex_source", uint64_t(nv) * 4);
  gpu::Buffer& tri_source = ws.at_least("triangle_source", std::max<uint64_t>(nt, 1) * 4);
  set.bind(gpu::B_SURFACE_VERTEX_SOURCE, source).bind(gpu::B_SURFACE_TRIANGLE_SOURCE, tri_source).bind(gpu::B_SURFACE_VERTICES, verts).bind(gpu::B_SURFACE_NORMALS, normals)
      .bind(gpu::B_SURFACE_VERTEX_VELOCITY, vvel).bind(gpu::B_SURFACE_TRIANGLES, tris);
  s.begin();
  gpu::SurfaceSourcesPush prow{};
  prow.n = nb * gpu::SURFACE_BRICK_ROWS;  // rows of 8 points
  prow.vertex_total = nv;
  prow.triangle_end = nv + nt;
  s.dispatch(ctx.pipeline("surface_list_sources"), set, prow, prow.n);
  gpu::StepPush pv{};
  pv.n = nv;
  s.dispatch(ctx.pipeline("surface_emit_vertices"), set, pv, nv);
  gpu::StepPush pt{};
  pt.n = nt;
  if (nt > 0) s.dispatch(ctx.pipeline("surface_emit_triangles"), set, pt, nt);
  s.submit_and_wait();
  stats_.gpu_emit_ms = ms_since(t3);
  stats_.pass_ms = s.pass_ms();

  auto t4 = Clock::now();
  auto v4 = verts.read<float>(uint64_t(nv) * 4), n4 = normals.read<float>(uint64_t(nv) * 4);
  mesh.points.resize(size_t(nv) * 3);
  mesh.normals.resize(size_t(nv) * 3);
  for (uint32_t i = 0; i < nv; ++i)
    for (int a = 0; a < 3; ++a) {
      mesh.points[3 * i + a] = v4[4 * i + a];
      mesh.normals[3 * i + a] = n4[4 * i + a];
    }
  if (with_velocity) {
    auto w4 = vvel.read<float>(uint64_t(nv) * 4);
    mesh.velocity.resize(size_t(nv) * 3);
    for (uint32_t i = 0; i < nv; ++i)
      for (int a = 0; a < 3; ++a) mesh.velocity[3 * i + a] = w4[4 * i + a];
  }
  mesh.triangles = tris.read<uint32_t>(uint64_t(nt) * 3);
  stats_.download_ms = ms_since(t4);
  return mesh;
}

}  // namespace vksph::surface
