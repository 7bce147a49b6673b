#pragma once
// Vulkan entry points loaded at run time from the loader (libvulkan.so.1), volk-style: the binary has no link-time
// dependency on Vulkan, so a missing loader is one clear error instead of a dynamic-linker failure, and
// SPPNET_VULKAN_LOADER can point at a loader carried to a machine that has a driver but no package.
// VK_NO_PROTOTYPES is defined for the whole project (CMakeLists.txt), so these globals are the only definitions.
#include <vulkan/vulkan.h>

#define SPPNET_VK_GLOBAL_FUNCTIONS(X)      \
  X(vkCreateInstance)                      \
  X(vkEnumerateInstanceVersion)            \
  X(vkEnumerateInstanceLayerProperties)    \
  X(vkEnumerateInstanceExtensionProperties)

#define SPPNET_VK_INSTANCE_FUNCTIONS(X)         \
  X(vkDestroyInstance)                          \
  X(vkEnumeratePhysicalDevices)                 \
  X(vkGetPhysicalDeviceProperties)              \
  X(vkGetPhysicalDeviceProperties2)             \
  X(vkGetPhysicalDeviceFeatures)                \
  X(vkGetPhysicalDeviceMemoryProperties)        \
  X(vkGetPhysicalDeviceQueueFamilyProperties)   \
  X(vkEnumerateDeviceExtensionProperties)       \
  X(vkCreateDevice)                             \
  X(vkDestroyDevice)                            \
  X(vkGetDeviceQueue)                           \
  X(vkDeviceWaitIdle)                           \
  X(vkQueueSubmit)                              \
  X(vkQueueWaitIdle)                            \
  X(vkCreateBuffer)                             \
  X(vkDestroyBuffer)                            \
  X(vkGetBufferMemoryRequirements)              \
  X(vkAllocateMemory)                           \
  X(vkFreeMemory)                               \
  X(vkBindBufferMemory)                         \
  X(vkCreateBufferView)                         \
  X(vkDestroyBufferView)                        \
  X(vkMapMemory)                                \
  X(vkUnmapMemory)                              \
  X(vkCreateShaderModule)                       \
  X(vkDestroyShaderModule)                      \
  X(vkCreateDescriptorSetLayout)                \
  X(vkDestroyDescriptorSetLayout)               \
  X(vkCreatePipelineLayout)                     \
  X(vkDestroyPipelineLayout)                    \
  X(vkCreatePipelineCache)                      \
  X(vkDestroyPipelineCache)                     \
  X(vkCreateComputePipelines)                   \
  X(vkDestroyPipeline)                          \
  X(vkCreateDescriptorPool)                     \
  X(vkDestroyDescriptorPool)                    \
  X(vkAllocateDescriptorSets)                   \
  X(vkUpdateDescriptorSets)                     \
  X(vkCreateCommandPool)                        \
  X(vkDestroyCommandPool)                       \
  X(vkAllocateCommandBuffers)                   \
  X(vkFreeCommandBuffers)                       \
  X(vkBeginCommandBuffer)                       \
  X(vkEndCommandBuffer)                         \
  X(vkCmdBindPipeline)                          \
  X(vkCmdBindDescriptorSets)                    \
  X(vkCmdPushConstants)                         \
  X(vkCmdDispatch)                              \
  X(vkCmdPipelineBarrier)                       \
  X(vkCmdCopyBuffer)                            \
  X(vkCmdFillBuffer)                            \
  X(vkCmdWriteTimestamp)                        \
  X(vkCmdResetQueryPool)                        \
  X(vkCreateQueryPool)                          \
  X(vkDestroyQueryPool)                         \
  X(vkGetQueryPoolResults)                      \
  X(vkCreateFence)                              \
  X(vkDestroyFence)                             \
  X(vkResetFences)                              \
  X(vkWaitForFences)

#define SPPNET_VK_DECLARE(name) extern PFN_##name name;
extern PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
SPPNET_VK_GLOBAL_FUNCTIONS(SPPNET_VK_DECLARE)
SPPNET_VK_INSTANCE_FUNCTIONS(SPPNET_VK_DECLARE)
#undef SPPNET_VK_DECLARE

namespace sppnet::rt {

// Opens the loader once per process; throws VulkanUnavailable with install advice when there is none.
void load_vulkan_loader();

// Resolves every instance- and device-level entry point for `instance`.
void load_instance_functions(VkInstance instance);

}  // namespace sppnet::rt
