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
  uint32_t buffers = 0;             // buffers, bindings 0..buffers-1: storage buffers unless in texel_ or image_bindings
  uint32_t texel_bindings = 0;      // bit i set: binding i is a uniform texel buffer of vec4 (samplerBuffer)
  uint32_t push_bytes = 0;          // size of the push-constant block
  std::vector<SpecConstant> spec;   // specialization constants
  // Bit i set: binding i is a storage texel buffer of vec4 (imageBuffer, rgba32f, read with imageLoad). Which of the
  // two a kernel reads was measured on lavapipe (BENCHMARKS.md): the GEMMs' texelFetch is faster at the paper's
  // size; batch norm's and the pyramid pooling's imageLoad is faster at the demo's and even at the paper's.
  uint32_t image_bindings = 0;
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
  bool image_binding(uint32_t i) const { return desc_.image_bindings >> i & 1u; }
  // The descriptor type of binding i: a uniform or a storage texel buffer, else a storage buffer.
  VkDescriptorType descriptor_type(uint32_t i) const;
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
