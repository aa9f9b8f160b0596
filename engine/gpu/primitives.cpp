#include "engine/gpu/primitives.h"

namespace vksph::gpu {

ExclusiveScan::ExclusiveScan(Context& ctx, const Buffer& data, uint64_t max_n)
    : ctx_(&ctx), wg_(ctx.workgroup_size()),
      blocks_(ctx, ((max_n + wg_ - 1) / wg_ + 1) * sizeof(uint32_t), "scan_blocks"), bindings_(ctx) {
  bindings_.bind(B_DATA, data).bind(B_BLOCKS, blocks_);
}

void ExclusiveScan::record(Stream& s, uint32_t n) const {
  uint32_t groups = block_count(n);
  Push p{};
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
  Push p{};
  p.n = n;
  uint32_t groups = (n + wg_ - 1) / wg_;
  if (n > 0) s.dispatch(ctx_->pipeline("reduce_max_blocks"), bindings_, p, n);
  p.n = groups;
  s.dispatch_groups(ctx_->pipeline("reduce_max_final"), bindings_, p, 1);
}

}  // namespace vksph::gpu
