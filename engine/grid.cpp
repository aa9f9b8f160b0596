#include "engine/grid.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace vksph {

uint32_t next_pow2(uint32_t n) {
  if (n > (1u << 31)) throw std::length_error("next_pow2: " + std::to_string(n) + " is past 2^31");
  uint32_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

ParticleBuffers::ParticleBuffers(gpu::Context& ctx, uint32_t n, uint32_t real_bytes, const std::string& prefix,
                                 gpu::Sizing sizing)
    : position(ctx, uint64_t(n) * 4 * real_bytes, prefix + "position", sizing),
      velocity(ctx, uint64_t(n) * 4 * real_bytes, prefix + "velocity", sizing),
      id(ctx, uint64_t(n) * 4, prefix + "id", sizing),
      position_sorted(ctx, uint64_t(n) * 4 * real_bytes, prefix + "position_sorted", sizing),
      velocity_sorted(ctx, uint64_t(n) * 4 * real_bytes, prefix + "velocity_sorted", sizing),
      id_sorted(ctx, uint64_t(n) * 4, prefix + "id_sorted", sizing) {}

NeighbourGrid::NeighbourGrid(gpu::Context& ctx, uint32_t count, uint32_t cell_count, GridSort sort,
                             const std::string& prefix, gpu::Sizing sizing)
    : ctx_(&ctx), count_(count),
      // only the bitonic network needs a power of two of pairs
      padded_(sort == GridSort::radix ? std::max<uint32_t>(count, 1) : next_pow2(std::max<uint32_t>(count, 1))),
      cell_count_(cell_count),
      sort_(sort),
      cell_key_(ctx, uint64_t(count) * 4, prefix + "cell_key", sizing),
      pairs_(ctx, uint64_t(padded_) * 8, prefix + "pairs", sizing),
      cell_start_(ctx, uint64_t(cell_count) * 4, prefix + "cell_start"),
      cell_end_(ctx, uint64_t(cell_count) * 4, prefix + "cell_end") {
  if (sort_ == GridSort::counting) {
    cell_counts_ = std::make_unique<gpu::Buffer>(ctx, (uint64_t(cell_count) + 1) * 4, prefix + "cell_count");
    cell_rank_ = std::make_unique<gpu::Buffer>(ctx, uint64_t(count) * 4, prefix + "cell_rank", sizing);
    scan_ = std::make_unique<gpu::ExclusiveScan>(ctx, *cell_counts_, uint64_t(cell_count) + 1);
  }
  if (sort_ == GridSort::radix)
    radix_ = std::make_unique<gpu::RadixSort>(ctx, pairs_, count, cell_count + 1, prefix, sizing);
}

uint64_t NeighbourGrid::bytes() const {
  uint64_t b = cell_key_.size() + pairs_.size() + cell_start_.size() + cell_end_.size();
  if (cell_counts_) b += cell_counts_->size() + cell_rank_->size() + scan_->blocks().size();
  if (radix_) b += radix_->bytes();
  return b;
}

void NeighbourGrid::bind(gpu::Bindings& set) const {
  set.bind(gpu::B_CELL_KEY, cell_key_).bind(gpu::B_PAIRS, pairs_).bind(gpu::B_CELL_START, cell_start_)
      .bind(gpu::B_CELL_END, cell_end_);
  if (cell_counts_) set.bind(gpu::B_CELL_COUNT, *cell_counts_).bind(gpu::B_CELL_RANK, *cell_rank_);
}

void NeighbourGrid::record_hash(gpu::Stream& s, const gpu::Bindings& set, const PassConfig& cfg) const {
  gpu::HashPush p{};
  p.n = count_;
  p.pair_count = padded_;
  s.dispatch(ctx_->pipeline("hash_particles", cfg.fp64, cfg.spec), set, p, padded_);
}

void NeighbourGrid::record_sort(gpu::Stream& s, const gpu::Bindings& set) const {
  // stable LSD radix sort of the hashed pairs (they come in index order): its own bindings
  if (sort_ == GridSort::radix) {
    radix_->record(s, count_);
    return;
  }
  if (sort_ == GridSort::counting) {
    // histogram (atomics) -> exclusive scan -> scatter -> rank inside each cell by index -> scatter
    gpu::CountingSortPush p{};
    p.n = count_;
    p.outside_bin = cell_count_;
    s.fill(*cell_counts_, 0);
    s.dispatch(ctx_->pipeline("count_cells"), set, p, count_);
    scan_->record(s, cell_count_ + 1);
    s.dispatch(ctx_->pipeline("scatter_cells"), set, p, count_);
    s.dispatch(ctx_->pipeline("rank_cells"), set, p, count_);
    s.dispatch(ctx_->pipeline("scatter_cells"), set, p, count_);
    return;
  }
  // Bitonic network over the padded pairs: log2(n) (log2(n) + 1) / 2 stages, up to
  // ctx.bitonic_fused() (at most 3, what shaders/bitonic_sort.comp holds; fewer for measuring)
  // consecutive strides of one block size per dispatch (in registers).
  const auto& pipe = ctx_->pipeline("bitonic_sort");
  const uint32_t max_fused = ctx_->bitonic_fused();
  gpu::BitonicPush p{};
  p.n = padded_;
  for (uint32_t k = 2; k <= padded_; k <<= 1)
    for (uint32_t j = k >> 1; j > 0;) {
      uint32_t fused = 1;
      while (fused < max_fused && (j >> fused) > 0) ++fused;
      p.block = k;
      p.stride = j;
      p.stages = fused;
      s.dispatch(pipe, set, p, padded_ >> fused);
      j >>= fused;
    }
}

void NeighbourGrid::record_build(gpu::Stream& s, const gpu::Bindings& set, const PassConfig& cfg,
                                 const ParticleBuffers& b, uint32_t real4_bytes) const {
  record_hash(s, set, cfg);
  record_sort(s, set);
  gpu::StepPush p{};
  p.n = count_;
  s.fill(cell_start_, gpu::CELL_EMPTY);
  s.dispatch(ctx_->pipeline("find_cell_ranges"), set, p, count_);
  s.dispatch(ctx_->pipeline("reorder_particles", cfg.fp64, cfg.spec), set, p, count_);
  s.copy(b.position_sorted, b.position, uint64_t(count_) * real4_bytes);
  s.copy(b.velocity_sorted, b.velocity, uint64_t(count_) * real4_bytes);
  s.copy(b.id_sorted, b.id, uint64_t(count_) * 4);
}

}  // namespace vksph
