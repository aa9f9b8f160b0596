// A command stream: dispatches with a barrier after each, one submit, per-pass GPU timestamps.
#pragma once

#include <vulkan/vulkan_raii.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/gpu/bindings.h"
#include "engine/gpu/buffer.h"
#include "engine/gpu/pipeline.h"
#include "shaders/shared/contract.h"

namespace vksph::gpu {

class Context;

// Records many dispatches into one command buffer with a barrier after each, submits once.
// With timing on, every labelled dispatch gets a pair of GPU timestamps keyed by its pass name.
class Stream {
 public:
  explicit Stream(Context& ctx, bool timing = false, uint32_t max_passes = 4096);

  void begin();
  // invocations are spread over 2D groups when they exceed maxComputeWorkGroupCount[0]. `push` is
  // the pass family's struct from the contract (StepPush, BitonicPush, ...): one of another size than
  // the pass's push-constant block is refused (std::logic_error).
  template <class P>
  void dispatch(const Pipeline& p, const Bindings& b, const P& push, uint64_t invocations) {
    static_assert(std::is_trivially_copyable_v<P> && sizeof(P) % 4 == 0 && sizeof(P) <= 128,
                  "push constants are a contract struct of 4-byte scalars");
    record_dispatch(p, b, &push, uint32_t(sizeof(P)), invocations);
  }
  template <class P>
  void dispatch_groups(const Pipeline& p, const Bindings& b, const P& push, uint32_t groups) {
    dispatch(p, b, push, uint64_t(groups) * p.workgroup_size());
  }
  void fill(const Buffer& buf, uint32_t value, uint64_t offset = 0, uint64_t bytes = VK_WHOLE_SIZE);
  void copy(const Buffer& src, const Buffer& dst, uint64_t bytes, uint64_t src_offset = 0,
            uint64_t dst_offset = 0);
  void submit_and_wait();

  // GPU milliseconds per pass name accumulated over every submit since the last reset.
  const std::map<std::string, double>& pass_ms() const { return pass_ms_; }
  void reset_timing() { pass_ms_.clear(); }
  // Timestamps cost a lot on lavapipe: callers may time only some submits (before begin()).
  void set_timing(bool on) { timing_ = on && has_queries_; }
  uint32_t recorded_dispatches() const { return dispatches_; }
  // The pass label of every dispatch recorded since the last take_log(), with the markers the
  // caller put in between (loops): what a step really recorded, for its plan.
  void mark(std::string marker) { log_.push_back(std::move(marker)); }
  std::vector<std::string> take_log() { return std::exchange(log_, {}); }
  vk::CommandBuffer cmd() { return *cmd_; }

 private:
  void record_dispatch(const Pipeline& p, const Bindings& b, const void* push, uint32_t push_bytes,
                       uint64_t invocations);
  void barrier();
  void label_begin(const std::string& name, uint32_t* query);
  void label_end(uint32_t query);
  Context* ctx_;
  bool has_queries_;
  bool timing_;
  uint32_t max_queries_;
  vk::raii::CommandBuffer cmd_{nullptr};
  vk::raii::Fence fence_{nullptr};
  vk::raii::QueryPool queries_{nullptr};
  std::vector<std::string> query_names_;
  std::vector<std::string> log_;
  std::map<std::string, double> pass_ms_;
  uint32_t dispatches_ = 0;
  bool recording_ = false;
};

}  // namespace vksph::gpu
