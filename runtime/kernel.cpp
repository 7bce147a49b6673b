#include "runtime/kernel.h"

#include <cstring>
#include <stdexcept>

#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/shaders.h"

namespace sppnet::rt {

uint32_t spec_float(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

Kernel::Kernel(Context& ctx, const KernelDesc& desc) : ctx_(&ctx), desc_(desc) {
  if (desc.texel_bindings & desc.image_bindings)
    throw std::invalid_argument("kernel '" + desc.shader + "': a binding is both a uniform and a storage texel buffer");
  const SpirvEntry& spirv = shader(desc.shader);
  if (desc.push_bytes > ctx.info().max_push_constants)
    throw std::invalid_argument("kernel '" + desc.shader + "' needs " + std::to_string(desc.push_bytes) +
                                " push-constant bytes; the device allows " +
                                std::to_string(ctx.info().max_push_constants));
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    std::vector<VkDescriptorSetLayoutBinding> bindings(desc.buffers);
    for (uint32_t i = 0; i < desc.buffers; ++i)
      bindings[i] = {i, descriptor_type(i), 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo dli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dli.bindingCount = desc.buffers;
    dli.pBindings = bindings.data();
    check(vkCreateDescriptorSetLayout(ctx.device(), &dli, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.push_bytes};
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &set_layout_;
    pli.pushConstantRangeCount = desc.push_bytes ? 1 : 0;
    pli.pPushConstantRanges = desc.push_bytes ? &range : nullptr;
    check(vkCreatePipelineLayout(ctx.device(), &pli, nullptr, &layout_), "vkCreatePipelineLayout");

    VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smi.codeSize = spirv.word_count * sizeof(uint32_t);
    smi.pCode = spirv.words;
    check(vkCreateShaderModule(ctx.device(), &smi, nullptr, &module), "vkCreateShaderModule");

    std::vector<VkSpecializationMapEntry> entries;
    std::vector<uint32_t> values;
    for (const SpecConstant& s : desc.spec) {
      entries.push_back({s.id, uint32_t(values.size() * sizeof(uint32_t)), sizeof(uint32_t)});
      values.push_back(s.value);
    }
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), values.size() * sizeof(uint32_t),
                              values.data()};
    VkComputePipelineCreateInfo cpi{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cpi.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cpi.stage.module = module;
    cpi.stage.pName = "main";
    cpi.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
    cpi.layout = layout_;
    check(vkCreateComputePipelines(ctx.device(), ctx.pipeline_cache(), 1, &cpi, nullptr, &pipeline_),
          ("vkCreateComputePipelines(" + desc.shader + ")").c_str());
  } catch (...) {
    if (module) vkDestroyShaderModule(ctx.device(), module, nullptr);
    release();
    throw;
  }
  vkDestroyShaderModule(ctx.device(), module, nullptr);
}

VkDescriptorType Kernel::descriptor_type(uint32_t i) const {
  if (image_binding(i)) return VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
  return texel_binding(i) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

Kernel::~Kernel() { release(); }

void Kernel::release() {
  VkDevice dev = ctx_->device();
  if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

}  // namespace sppnet::rt
