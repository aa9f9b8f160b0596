#include "engine/gpu/pipeline.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "engine/gpu/context.h"

namespace vksph::gpu {

std::vector<uint32_t> declared_bindings(std::span<const uint32_t> spirv) {
  std::vector<uint32_t> out;
  constexpr uint32_t OP_DECORATE = 71, DECORATION_BINDING = 33;
  for (size_t i = 5; i < spirv.size();) {  // after the 5-word header: instructions (word count << 16 | opcode)
    uint32_t words = spirv[i] >> 16, op = spirv[i] & 0xffff;
    if (words == 0 || i + words > spirv.size()) break;
    if (op == OP_DECORATE && words >= 4 && spirv[i + 2] == DECORATION_BINDING) out.push_back(spirv[i + 3]);
    i += words;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

uint32_t push_constant_bytes(std::span<const uint32_t> spirv) {
  constexpr uint32_t OP_TYPE_INT = 21, OP_TYPE_FLOAT = 22, OP_TYPE_STRUCT = 30, OP_TYPE_POINTER = 32,
                     OP_VARIABLE = 59, OP_MEMBER_DECORATE = 72, DECORATION_OFFSET = 35, PUSH_CONSTANT = 9;
  std::map<uint32_t, uint32_t> scalar_bytes, pointee;               // type id -> bytes; pointer id -> type
  std::map<uint32_t, std::vector<uint32_t>> members;                 // struct id -> member type ids
  std::map<uint32_t, std::map<uint32_t, uint32_t>> offsets;          // struct id -> member -> offset
  uint32_t block_pointer = 0;
  for (size_t i = 5; i < spirv.size();) {
    uint32_t words = spirv[i] >> 16, op = spirv[i] & 0xffff;
    if (words == 0 || i + words > spirv.size()) break;
    const uint32_t* w = &spirv[i];
    if ((op == OP_TYPE_INT || op == OP_TYPE_FLOAT) && words >= 3) scalar_bytes[w[1]] = w[2] / 8;
    if (op == OP_TYPE_STRUCT) members[w[1]].assign(w + 2, w + words);
    if (op == OP_TYPE_POINTER && words >= 4 && w[2] == PUSH_CONSTANT) pointee[w[1]] = w[3];
    if (op == OP_VARIABLE && words >= 4 && w[3] == PUSH_CONSTANT) block_pointer = w[1];
    if (op == OP_MEMBER_DECORATE && words >= 5 && w[3] == DECORATION_OFFSET) offsets[w[1]][w[2]] = w[4];
    i += words;
  }
  if (block_pointer == 0) return 0;
  // the block (PushBlock { Family pc; }) holds the family's struct as its one member
  uint32_t type = pointee[block_pointer];
  while (members.count(type) && members[type].size() == 1 && members.count(members[type][0])) type = members[type][0];
  uint32_t end = 0;
  for (uint32_t m = 0; m < members[type].size(); ++m) {
    auto size = scalar_bytes.find(members[type][m]);
    if (size == scalar_bytes.end()) throw std::logic_error("push constants hold only scalars (contract.h)");
    end = std::max(end, offsets[type][m] + size->second);
  }
  return end;
}

Pipeline::Pipeline(Context& ctx, std::string name, bool fp64, const SpecValues& spec)
    : name_(std::move(name)), workgroup_size_(ctx.workgroup_size()), module_(nullptr), set_layout_(nullptr),
      layout_(nullptr), pipeline_(nullptr) {
  auto code = shader_spirv(name_, fp64);
  if (code.empty()) throw std::runtime_error("no embedded shader named " + name_);
  bindings_ = declared_bindings(code);
  push_bytes_ = push_constant_bytes(code);
  for (uint32_t b : bindings_)
    if (b >= BINDING_COUNT)
      throw std::logic_error(name_ + " declares binding " + std::to_string(b) + ", outside the contract");
  for (auto& [id, v] : spec)
    if (id == SPEC_WORKGROUP_SIZE) workgroup_size_ = v;
  if (ctx.planning()) return;
  if (bindings_.size() > ctx.max_push_descriptors())
    throw std::logic_error(name_ + " declares " + std::to_string(bindings_.size()) + " buffers; " + ctx.info().name +
                           " pushes at most " + std::to_string(ctx.max_push_descriptors()) + " per pass");
  std::vector<vk::DescriptorSetLayoutBinding> slots;
  for (uint32_t b : bindings_)
    slots.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1, vk::ShaderStageFlagBits::eCompute);
  set_layout_ = vk::raii::DescriptorSetLayout(
      ctx.device(), vk::DescriptorSetLayoutCreateInfo(vk::DescriptorSetLayoutCreateFlagBits::ePushDescriptorKHR, slots));
  vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0, push_bytes_);
  vk::DescriptorSetLayout set_layouts[] = {*set_layout_};
  vk::PipelineLayoutCreateInfo layout_info({}, set_layouts);
  if (push_bytes_ > 0) layout_info.setPushConstantRanges(range);
  layout_ = vk::raii::PipelineLayout(ctx.device(), layout_info);
  module_ = vk::raii::ShaderModule(ctx.device(), vk::ShaderModuleCreateInfo({}, code.size_bytes(), code.data()));
  std::vector<vk::SpecializationMapEntry> entries;
  std::vector<uint32_t> values;
  for (auto& [id, v] : spec) {
    entries.emplace_back(id, static_cast<uint32_t>(values.size() * 4), 4);
    values.push_back(v);
  }
  vk::SpecializationInfo si(static_cast<uint32_t>(entries.size()), entries.data(), values.size() * 4, values.data());
  vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *module_, "main", &si);
  pipeline_ = vk::raii::Pipeline(ctx.device(), nullptr, vk::ComputePipelineCreateInfo({}, stage, *layout_));
}

}  // namespace vksph::gpu
