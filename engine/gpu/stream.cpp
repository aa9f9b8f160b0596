#include "engine/gpu/stream.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/gpu/context.h"

namespace vksph::gpu {

Stream::Stream(Context& ctx, bool timing, uint32_t max_passes)
    : ctx_(&ctx), has_queries_(timing && ctx.has_timestamps()), timing_(has_queries_), max_queries_(2 * max_passes) {
  if (ctx.planning()) return;
  vk::raii::CommandBuffers cbs(ctx.device(),
                               vk::CommandBufferAllocateInfo(*ctx.command_pool(), vk::CommandBufferLevel::ePrimary, 1));
  cmd_ = std::move(cbs[0]);
  fence_ = vk::raii::Fence(ctx.device(), vk::FenceCreateInfo());
  if (has_queries_)
    queries_ = vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo({}, vk::QueryType::eTimestamp, max_queries_));
}

void Stream::begin() {
  recording_ = true;
  dispatches_ = 0;
  if (ctx_->planning()) return;
  cmd_.reset();
  cmd_.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  query_names_.clear();
  if (timing_) cmd_.resetQueryPool(*queries_, 0, max_queries_);
}

void Stream::barrier() {
  using A = vk::AccessFlagBits;
  vk::MemoryBarrier mb(A::eShaderWrite | A::eTransferWrite,
                       A::eShaderRead | A::eShaderWrite | A::eTransferRead | A::eTransferWrite);
  using P = vk::PipelineStageFlagBits;
  cmd_.pipelineBarrier(P::eComputeShader | P::eTransfer, P::eComputeShader | P::eTransfer, {}, mb, {}, {});
}

void Stream::label_begin(const std::string& name, uint32_t* query) {
  if (ctx_->has_debug_labels()) cmd_.beginDebugUtilsLabelEXT(vk::DebugUtilsLabelEXT(name.c_str()));
  *query = UINT32_MAX;
  if (timing_ && query_names_.size() * 2 + 2 <= max_queries_) {
    *query = static_cast<uint32_t>(query_names_.size() * 2);
    query_names_.push_back(name);
    cmd_.writeTimestamp(vk::PipelineStageFlagBits::eTopOfPipe, *queries_, *query);
  }
}

void Stream::label_end(uint32_t query) {
  if (query != UINT32_MAX) cmd_.writeTimestamp(vk::PipelineStageFlagBits::eBottomOfPipe, *queries_, query + 1);
  if (ctx_->has_debug_labels()) cmd_.endDebugUtilsLabelEXT();
}

void Stream::record_dispatch(const Pipeline& p, const Bindings& b, const void* push, uint32_t push_bytes,
                             uint64_t invocations) {
  if (push_bytes != p.push_bytes())
    throw std::logic_error(p.name() + " takes " + std::to_string(p.push_bytes()) + " bytes of push constants, given " +
                           std::to_string(push_bytes) + " (its family's struct in shaders/shared/contract.h)");
  uint64_t groups = (invocations + p.workgroup_size() - 1) / p.workgroup_size();
  if (groups == 0) return;
  uint64_t gx = std::min<uint64_t>(groups, ctx_->max_group_count_x());
  uint64_t gy = (groups + gx - 1) / gx;
  log_.push_back(p.name());
  ++dispatches_;
  if (ctx_->planning()) return;
  uint32_t q;
  label_begin(p.name(), &q);
  cmd_.bindPipeline(vk::PipelineBindPoint::eCompute, p.handle());
  // The bindings the pass declares, from the table (a declared binding left unbound is one the
  // pass does not reach under its constants: it is not pushed).
  std::vector<vk::DescriptorBufferInfo> infos;
  infos.reserve(p.bindings().size());
  std::vector<vk::WriteDescriptorSet> writes;
  writes.reserve(p.bindings().size());
  for (uint32_t binding : p.bindings()) {
    if (!b.bound(binding)) continue;
    infos.emplace_back(b.buffer(binding), 0, VK_WHOLE_SIZE);
    writes.emplace_back(vk::DescriptorSet{}, binding, 0, 1, vk::DescriptorType::eStorageBuffer, nullptr, &infos.back());
  }
  if (!writes.empty()) cmd_.pushDescriptorSetKHR(vk::PipelineBindPoint::eCompute, p.layout(), 0, writes);
  cmd_.pushConstants<uint8_t>(p.layout(), vk::ShaderStageFlagBits::eCompute, 0,
                              vk::ArrayProxy<const uint8_t>(push_bytes, static_cast<const uint8_t*>(push)));
  cmd_.dispatch(static_cast<uint32_t>(gx), static_cast<uint32_t>(gy), 1);
  label_end(q);
  barrier();
}

void Stream::fill(const Buffer& buf, uint32_t value, uint64_t offset, uint64_t bytes) {
  if (ctx_->planning()) return;
  cmd_.fillBuffer(buf.handle(), offset, bytes, value);
  barrier();
}

void Stream::copy(const Buffer& src, const Buffer& dst, uint64_t bytes, uint64_t src_offset, uint64_t dst_offset) {
  if (bytes == 0 || ctx_->planning()) return;
  cmd_.copyBuffer(src.handle(), dst.handle(), vk::BufferCopy(src_offset, dst_offset, bytes));
  barrier();
}

void Stream::submit_and_wait() {
  recording_ = false;
  if (ctx_->planning()) return;
  cmd_.end();
  vk::CommandBuffer raw = *cmd_;
  ctx_->device().resetFences(*fence_);
  ctx_->queue().submit(vk::SubmitInfo({}, {}, raw), *fence_);
  if (ctx_->device().waitForFences(*fence_, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    throw std::runtime_error("vulkan: waiting for the step failed (device lost?)");
  if (timing_ && !query_names_.empty()) {
    auto [res, stamps] = queries_.getResults<uint64_t>(0, static_cast<uint32_t>(query_names_.size() * 2),
                                                        query_names_.size() * 2 * sizeof(uint64_t), sizeof(uint64_t),
                                                        vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    for (size_t i = 0; i < query_names_.size(); ++i) {
      double ms = double(stamps[2 * i + 1] - stamps[2 * i]) * ctx_->timestamp_period_ns() * 1e-6;
      pass_ms_[query_names_[i]] += ms;
    }
  }
}

}  // namespace vksph::gpu
