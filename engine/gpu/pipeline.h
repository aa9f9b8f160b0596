// A compute pipeline from embedded SPIR-V (one owner of its module and pipeline).
#pragma once

#include <vulkan/vulkan_raii.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace vksph::gpu {

using SpecValues = std::vector<std::pair<uint32_t, uint32_t>>;  // (constant_id, value)

class Context;

// The bindings a SPIR-V module declares (OpDecorate <variable> Binding <n>), ascending.
std::vector<uint32_t> declared_bindings(std::span<const uint32_t> spirv);
// The size in bytes of a SPIR-V module's push-constant block (its family's struct in the contract;
// 0 when it has none): the end of its last member.
uint32_t push_constant_bytes(std::span<const uint32_t> spirv);

// A compute pipeline from embedded SPIR-V with its specialization constants. Its layout holds the
// bindings its shader declares (a push-descriptor set) and a push-constant range of its block's size.
class Pipeline {
 public:
  Pipeline(Context& ctx, std::string name, bool fp64, const SpecValues& spec);
  const std::string& name() const { return name_; }
  uint32_t workgroup_size() const { return workgroup_size_; }
  const std::vector<uint32_t>& bindings() const { return bindings_; }
  uint32_t push_bytes() const { return push_bytes_; }  // size of the pass's push-constant struct
  vk::Pipeline handle() const { return *pipeline_; }
  vk::PipelineLayout layout() const { return *layout_; }

 private:
  std::string name_;
  uint32_t workgroup_size_;
  std::vector<uint32_t> bindings_;
  uint32_t push_bytes_ = 0;
  vk::raii::ShaderModule module_;
  vk::raii::DescriptorSetLayout set_layout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace vksph::gpu
