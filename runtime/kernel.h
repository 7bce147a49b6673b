#pragma once
// A compute pipeline made from embedded SPIR-V: `buffers` storage buffers at bindings 0..buffers-1, a push-constant
// block of `push_bytes`, and specialization constants (id → 32-bit value) such as workgroup and tile sizes.
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/vulkan_api.h"

namespace sppnet::rt {

class Context;
struct SpirvEntry;

struct SpecConstant {
  uint32_t id;
  uint32_t value;  // bit pattern: use spec_float() for float constants
};
uint32_t spec_float(float v);

struct KernelDesc {
  std::string shader;               // name in shaders/shaders.cmake
  uint32_t buffers = 0;             // buffers, bindings 0..buffers-1: storage buffers unless in texel_bindings
  uint32_t texel_bindings = 0;      // bit i set: binding i is a uniform texel buffer of vec4 (samplerBuffer)
  uint32_t push_bytes = 0;          // size of the push-constant block
  std::vector<SpecConstant> spec;   // specialization constants
};

class Kernel {
 public:
  Kernel(Context& ctx, const KernelDesc& desc);
  ~Kernel();
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  const std::string& name() const { return desc_.shader; }
  uint32_t buffer_count() const { return desc_.buffers; }
  bool texel_binding(uint32_t i) const { return desc_.texel_bindings >> i & 1u; }
  uint32_t push_bytes() const { return desc_.push_bytes; }
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }

 private:
  void release();
  Context* ctx_;
  KernelDesc desc_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace sppnet::rt
