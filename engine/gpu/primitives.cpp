#include "engine/gpu/primitives.h"

#include <algorithm>
#include <bit>

namespace vksph::gpu {

ExclusiveScan::ExclusiveScan(Context& ctx, const Buffer& data, uint64_t max_n)
    : ctx_(&ctx), wg_(ctx.workgroup_size()),
      blocks_(ctx, ((max_n + wg_ - 1) / wg_ + 1) * sizeof(uint32_t), "scan_blocks"), bindings_(ctx) {
  bindings_.bind(B_DATA, data).bind(B_BLOCKS, blocks_);
}

void ExclusiveScan::record(Stream& s, uint32_t n) const {
  uint32_t groups = block_count(n);
  StepPush p{};
  p.n = n;
  if (n == 0) {
    s.fill(blocks_, 0, 0, sizeof(uint32_t));
    return;
  }
  s.dispatch(ctx_->pipeline("scan_blocks"), bindings_, p, n);
  p.n = groups;
  s.dispatch_groups(ctx_->pipeline("scan_block_sums"), bindings_, p, 1);
  p.n = n;
  s.dispatch(ctx_->pipeline("add_block_offsets"), bindings_, p, n);
}

ReduceMax::ReduceMax(Context& ctx, const Buffer& data, uint64_t max_n)
    : ctx_(&ctx), wg_(ctx.workgroup_size()),
      blocks_(ctx, ((max_n + wg_ - 1) / wg_ + 1) * sizeof(float), "reduce_blocks"), bindings_(ctx) {
  bindings_.bind(B_DATA, data).bind(B_BLOCKS, blocks_);
}

void ReduceMax::record(Stream& s, uint32_t n) const {
  StepPush p{};
  p.n = n;
  uint32_t groups = (n + wg_ - 1) / wg_;
  if (n > 0) s.dispatch(ctx_->pipeline("reduce_max_blocks"), bindings_, p, n);
  p.n = groups;
  s.dispatch_groups(ctx_->pipeline("reduce_max_final"), bindings_, p, 1);
}

namespace {
// One invocation walks a tile of kRadixTile pairs (and the scan a chunk of as many counts); digits
// of at most kRadixMaxBits bits keep the counts at (2^bits / tile) = at most one uint per pair.
constexpr uint32_t kRadixTile = 64, kRadixMaxBits = 6;

uint32_t key_bits(uint32_t key_bins) {
  return std::max(1u, uint32_t(std::bit_width(std::max(key_bins, 1u) - 1u)));
}
uint32_t radix_passes(uint32_t key_bins) { return (key_bits(key_bins) + kRadixMaxBits - 1) / kRadixMaxBits; }
uint32_t radix_digit_bits(uint32_t key_bins) {
  return (key_bits(key_bins) + radix_passes(key_bins) - 1) / radix_passes(key_bins);
}
uint64_t radix_tiles(uint32_t n) { return (uint64_t(std::max(n, 1u)) + kRadixTile - 1) / kRadixTile; }
uint64_t radix_count_slots(uint32_t max_n, uint32_t key_bins) {
  return radix_tiles(max_n) << radix_digit_bits(key_bins);
}
}  // namespace

RadixSort::RadixSort(Context& ctx, const Buffer& pairs, uint32_t max_n, uint32_t key_bins, const std::string& prefix,
                     Sizing sizing)
    : ctx_(&ctx), pairs_(&pairs), key_bins_(std::max(key_bins, 1u)), passes_(radix_passes(key_bins)),
      digit_bits_(radix_digit_bits(key_bins)),
      scratch_(ctx, uint64_t(std::max(max_n, 1u)) * 8, prefix + "radix_pairs", sizing),
      counts_(ctx, radix_count_slots(max_n, key_bins) * 4, prefix + "radix_counts", sizing),
      chunk_sums_(ctx, (radix_count_slots(max_n, key_bins) / kRadixTile + 1) * 4, prefix + "radix_chunk_sums", sizing),
      scan_(ctx, chunk_sums_, radix_count_slots(max_n, key_bins) / kRadixTile + 1), to_scratch_(ctx), to_pairs_(ctx),
      chunks_(ctx) {
  to_scratch_.bind(B_RADIX_IN, pairs).bind(B_RADIX_OUT, scratch_).bind(B_RADIX_COUNTS, counts_);
  to_pairs_.bind(B_RADIX_IN, scratch_).bind(B_RADIX_OUT, pairs).bind(B_RADIX_COUNTS, counts_);
  chunks_.bind(B_RADIX_COUNTS, counts_).bind(B_DATA, chunk_sums_);
}

void RadixSort::record(Stream& s, uint32_t n) const {
  if (n == 0) return;
  const uint32_t tiles = uint32_t(radix_tiles(n));
  const uint32_t slots = tiles << digit_bits_;
  const SpecValues tile{{SPEC_RADIX_TILE, kRadixTile}};
  const Pipeline& count = ctx_->pipeline("radix_count_digits", false, tile);
  const Pipeline& scatter = ctx_->pipeline("radix_scatter_digits", false, tile);
  const Pipeline& sum_chunks = ctx_->pipeline("radix_sum_chunks", false, tile);
  const Pipeline& scan_chunks = ctx_->pipeline("radix_scan_chunks", false, tile);
  const uint32_t chunks = (slots + kRadixTile - 1) / kRadixTile;
  StepPush q{};
  q.n = slots;
  RadixDigitPush p{};
  p.n = n;
  p.outside_bin = key_bins_ - 1;  // counting_bin: KEY_OUTSIDE -> the last bin
  p.digit_bits = digit_bits_;
  // One stable counting sort per digit, least significant first, pairs <-> scratch.
  for (uint32_t pass = 0; pass < passes_; ++pass) {
    const Bindings& set = pass % 2 == 0 ? to_scratch_ : to_pairs_;
    p.digit_shift = pass * digit_bits_;
    s.fill(counts_, 0, 0, uint64_t(slots) * 4);
    s.dispatch(count, set, p, tiles);
    // exclusive scan of the counts: serial chunks, their totals scanned, the chunks again
    s.dispatch(sum_chunks, chunks_, q, chunks);
    scan_.record(s, chunks);
    s.dispatch(scan_chunks, chunks_, q, chunks);
    s.dispatch(scatter, set, p, tiles);
  }
  if (passes_ % 2 == 1) s.copy(scratch_, *pairs_, uint64_t(n) * 8);
}

}  // namespace vksph::gpu
