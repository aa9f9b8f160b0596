// Device-wide primitives on the dispatcher: exclusive prefix sum of uints, maximum of floats.
#pragma once

#include "engine/gpu/context.h"

namespace vksph::gpu {

// In-place exclusive prefix sum of data[0, n); the total lands in blocks()[block_count(n)].
class ExclusiveScan {
 public:
  ExclusiveScan(Context& ctx, const Buffer& data, uint64_t max_n);
  void record(Stream& s, uint32_t n) const;
  uint32_t block_count(uint32_t n) const { return (n + wg_ - 1) / wg_; }
  const Buffer& blocks() const { return blocks_; }

 private:
  Context* ctx_;
  uint32_t wg_;
  Buffer blocks_;
  Bindings bindings_;
};

// Maximum of data[0, n) (floats); the result lands in result()[0] (-inf for n = 0).
class ReduceMax {
 public:
  ReduceMax(Context& ctx, const Buffer& data, uint64_t max_n);
  void record(Stream& s, uint32_t n) const;
  const Buffer& result() const { return blocks_; }

 private:
  Context* ctx_;
  uint32_t wg_;
  Buffer blocks_;
  Bindings bindings_;
};

}  // namespace vksph::gpu
