#include "engine/probes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vksph {
namespace {

static_assert(uint32_t(ProbeKind::pressure) == gpu::PROBE_PRESSURE);
static_assert(uint32_t(ProbeKind::velocity) == gpu::PROBE_VELOCITY);
static_assert(uint32_t(ProbeKind::height) == gpu::PROBE_HEIGHT);
static_assert(uint32_t(ProbeKind::force) == gpu::PROBE_FORCE);
static_assert(uint32_t(HeightDefinition::threshold) == gpu::PROBE_HEIGHT_THRESHOLD);
static_assert(uint32_t(HeightDefinition::integrated) == gpu::PROBE_HEIGHT_INTEGRATED);

constexpr double kTimeTol = 1e-12;  // relative: two sample times this close are one

bool same_time(double a, double b) { return std::abs(a - b) <= kTimeTol * std::max(1.0, std::abs(b)); }
// Sample time tk is due by time t.
bool covered(double tk, double t) { return tk < t || same_time(tk, t); }

// The smallest k with k * e > t (beyond rounding).
uint64_t first_index_after(double t, double e) {
  double k = std::floor(t / e + 1e-9) + 1;
  return k > 0 ? uint64_t(k) : 0;
}

template <class T>
void put(std::vector<uint8_t>& b, T v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  b.insert(b.end(), p, p + sizeof v);
}
template <class T>
T get(const std::vector<uint8_t>& b, size_t& at) {
  if (at + sizeof(T) > b.size()) throw std::runtime_error("probe state in the checkpoint is truncated");
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

uint64_t point_count_of(const ProbePoints& p) { return std::max<uint64_t>(p.points.size(), 1); }

}  // namespace

ProbeSampler::ProbeSampler(gpu::Context& ctx, const Model& m, uint32_t real_bytes)
    : ctx_(&ctx), probes_(m.scene.probes), dimension_(m.dimension), real_bytes_(real_bytes),
      dt_max_(m.scene.time_step.dt), end_time_(m.scene.simulation.end_time), points_(probe_points(m.scene)),
      columns_(probe_columns(m.scene)),
      point_buf_(ctx, 2 * 4 * real_bytes * point_count_of(points_), "probe_points"),
      value_buf_(ctx, 4 * real_bytes * point_count_of(points_), "probe_point_values"),
      table_buf_(ctx, sizeof(gpu::ProbeEntry) * std::max<size_t>(probes_.size(), 1), "probe_table"),
      ring_(ctx, 4ull * real_bytes * probes_.size() * (kRingSlots + 1), "probe_ring"), set_(ctx) {
  for (const auto& p : probes_) interval_.push_back(probe_interval(m.scene, p));
  next_k_.assign(probes_.size(), 0);
  std::vector<double> pts;
  for (const auto& q : points_.points)
    pts.insert(pts.end(), {q.x[0], q.x[1], q.x[2], q.level, q.area[0], q.area[1], q.area[2], q.dz});
  std::vector<gpu::ProbeEntry> table;
  for (size_t i = 0; i < probes_.size(); ++i)
    table.push_back({points_.ranges[i][0], points_.ranges[i][1], uint32_t(probes_[i].kind), uint32_t(probes_[i].height)});
  if (!ctx.planning()) {
    if (real_bytes == 8) {
      point_buf_.upload(pts.data(), pts.size() * 8);
    } else {
      std::vector<float> f(pts.begin(), pts.end());
      point_buf_.upload(f.data(), f.size() * 4);
    }
    table_buf_.upload(table.data(), table.size() * sizeof(gpu::ProbeEntry));
  }
}

void ProbeSampler::bind_buffers() {
  set_.bind(gpu::B_PROBE_POINTS, point_buf_).bind(gpu::B_PROBE_POINT_VALUES, value_buf_)
      .bind(gpu::B_PROBE_TABLE, table_buf_).bind(gpu::B_PROBE_RING, ring_);
}

bool ProbeSampler::crosses(double t_start, double t_end) const {
  for (size_t i = 0; i < probes_.size(); ++i) {
    const double e = interval_[i];
    // the first sample time not covered by t_start (the same test as the rows': <= within rounding)
    double k = std::max(0.0, std::floor(t_start / e) - 1);
    while (covered(k * e, t_start)) ++k;
    if (covered(k * e, t_end) && covered(k * e, end_time_)) return true;
  }
  return false;
}

void ProbeSampler::record_slot(gpu::Stream& s, const PassConfig& cfg, uint32_t slot, bool pressure_presort) {
  gpu::StepPush p{};
  p.n = uint32_t(points_.points.size());
  p.flags = pressure_presort ? gpu::FLAG_PRESSURE_PRESORT : 0u;
  s.dispatch(ctx_->pipeline("sample_probe_points", cfg.fp64, cfg.spec), set_, p, p.n);
  gpu::ProbeRingPush q{};
  q.n = uint32_t(probes_.size());
  q.ring_slot = slot;
  s.dispatch(ctx_->pipeline("finish_probes", cfg.fp64, cfg.spec), set_, q, q.n);
}

void ProbeSampler::record(gpu::Stream& s, const PassConfig& cfg, uint64_t step, double t, bool pressure_presort) {
  if (pending_.size() == kRingSlots) process_pending();  // the ring is full: read it (earlier submits are done)
  const uint32_t slot = uint32_t(pending_.size());
  record_slot(s, cfg, slot, pressure_presort);
  pending_.push_back({slot, step, t});
  has_recorded_ = true, recorded_step_ = step;
}

void ProbeSampler::retime(uint64_t step, double t) {
  if (!pending_.empty() && pending_.back().step == step) pending_.back().t = t;
}

void ProbeSampler::record_measurement(gpu::Stream& s, const PassConfig& cfg, bool pressure_presort) {
  record_slot(s, cfg, kRingSlots, pressure_presort);
}

std::vector<double> ProbeSampler::read_measurement() const { return read_slot(kRingSlots); }

std::vector<double> ProbeSampler::read_slot(uint32_t slot) const {
  const uint64_t n = 4ull * probes_.size();
  std::vector<double> raw(n);
  if (ctx_->planning()) return std::vector<double>(columns_.size(), 0.0);
  if (real_bytes_ == 8) {
    raw = ring_.read<double>(n, 8 * n * slot);
  } else {
    auto f = ring_.read<float>(n, 4 * n * slot);
    std::copy(f.begin(), f.end(), raw.begin());
  }
  std::vector<double> out;
  for (size_t i = 0; i < probes_.size(); ++i)
    for (int c = 0; c < probe_value_count_of(i); ++c) out.push_back(raw[4 * i + size_t(c)]);
  return out;
}

void ProbeSampler::process_pending() {
  struct Value {
    double t;
    size_t probe;
  };
  for (const auto& pd : pending_) {
    const std::vector<double> v = read_slot(pd.slot);
    // every sample time in (last sample, this sample]: interpolated linearly between the two
    std::vector<std::pair<double, std::vector<double>>> due;  // (t, values per column, NaN elsewhere)
    size_t col = 0;
    for (size_t i = 0; i < probes_.size(); ++i) {
      const int nc = probe_value_count_of(i);
      const double e = interval_[i];
      for (;; ++next_k_[i]) {
        const double tk = double(next_k_[i]) * e;
        if (!covered(tk, pd.t) || !covered(tk, end_time_)) break;
        const bool exact = same_time(tk, pd.t) || !has_last_ || !(pd.t > last_t_);
        const double w = exact ? 1.0 : std::clamp((tk - last_t_) / (pd.t - last_t_), 0.0, 1.0);
        auto it = std::find_if(due.begin(), due.end(), [&](const auto& r) { return same_time(r.first, tk); });
        if (it == due.end()) {
          due.push_back({tk, std::vector<double>(columns_.size(), NAN)});
          it = due.end() - 1;
        }
        for (int c = 0; c < nc; ++c)
          it->second[col + size_t(c)] = exact ? v[col + size_t(c)] : last_[col + size_t(c)] + w * (v[col + size_t(c)] - last_[col + size_t(c)]);
      }
      col += size_t(nc);
    }
    std::sort(due.begin(), due.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [t, vals] : due) rows_.push_back({t, std::move(vals)});
    has_last_ = true;
    last_step_ = pd.step;
    last_t_ = pd.t;
    last_ = v;
  }
  pending_.clear();
}

std::vector<ProbeRow> ProbeSampler::take_rows() {
  process_pending();
  return std::exchange(rows_, {});
}

std::vector<uint8_t> ProbeSampler::state() const {
  if (!pending_.empty()) throw std::logic_error("ProbeSampler::state before take_rows");
  std::vector<uint8_t> b;
  put<uint32_t>(b, 1);  // version
  put<uint32_t>(b, uint32_t(probes_.size()));
  for (size_t i = 0; i < probes_.size(); ++i) put<double>(b, interval_[i]), put<uint64_t>(b, next_k_[i]);
  put<uint32_t>(b, has_last_ ? 1u : 0u);
  put<uint64_t>(b, last_step_);
  put<double>(b, last_t_);
  put<uint32_t>(b, uint32_t(last_.size()));
  for (double x : last_) put<double>(b, x);
  return b;
}

void ProbeSampler::restore_state(const std::vector<uint8_t>& b, double t) {
  pending_.clear();
  rows_.clear();
  has_last_ = has_recorded_ = false;
  last_.clear();
  for (size_t i = 0; i < probes_.size(); ++i) next_k_[i] = first_index_after(t, interval_[i]);
  if (b.empty()) return;
  size_t at = 0;
  if (get<uint32_t>(b, at) != 1 || get<uint32_t>(b, at) != probes_.size())
    throw std::runtime_error("probe state in the checkpoint does not match the scene's probes");
  for (size_t i = 0; i < probes_.size(); ++i) {
    const double e = get<double>(b, at);
    const uint64_t k = get<uint64_t>(b, at);
    if (e == interval_[i]) next_k_[i] = k;  // else the interval changed on resume (output.every): from t on
  }
  has_last_ = get<uint32_t>(b, at) != 0;
  last_step_ = get<uint64_t>(b, at);
  last_t_ = get<double>(b, at);
  has_recorded_ = has_last_, recorded_step_ = last_step_;
  const uint32_t n = get<uint32_t>(b, at);
  for (uint32_t c = 0; c < n; ++c) last_.push_back(get<double>(b, at));
  if (has_last_ && last_.size() != columns_.size())
    throw std::runtime_error("probe state in the checkpoint does not match the scene's probes");
}

}  // namespace vksph
