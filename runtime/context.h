#pragma once
// The Vulkan instance, the chosen physical device, its compute queue and the objects every kernel shares
// (command pool, pipeline cache). One Context per process is the usual case; tests make several.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "runtime/vulkan_api.h"

namespace sppnet::rt {

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;    // "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other"
  std::string driver;  // driver name and info, e.g. "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)"
  std::string api_version;
  uint64_t device_local_bytes = 0;
  uint32_t subgroup_size = 0;
  uint64_t max_storage_buffer_range = 0;
  uint64_t max_texel_buffer_elements = 0;
  uint32_t max_shared_memory = 0;
  uint32_t max_push_constants = 0;
  uint32_t max_workgroup_invocations = 0;
  uint32_t max_workgroup_count_x = 0;
  float timestamp_period_ns = 0;
  bool timestamps = false;
  bool is_cpu() const { return type == "CPU"; }
};

struct ContextOptions {
  std::optional<uint32_t> device;  // index into list_devices(); default: $SPPNET_DEVICE, else the first GPU
  bool validation = false;         // also on when $SPPNET_VALIDATION=1
  bool profile = false;            // timestamp queries around every dispatch (also $SPPNET_PROFILE=1)
  bool force_staging = false;      // never map buffers, always copy through staging (as on discrete GPUs); tests
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Every Vulkan device the loader reports (makes a short-lived instance).
  static std::vector<DeviceInfo> list_devices();

  const DeviceInfo& info() const { return info_; }
  bool profiling() const { return profile_; }
  bool validation_enabled() const { return validation_; }
  bool force_staging() const { return force_staging_; }

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  VkCommandPool command_pool() const { return command_pool_; }
  VkPipelineCache pipeline_cache() const { return pipeline_cache_; }

  // A memory type index with all `required` flags (and `preferred` too when one has them); throws if none.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) const;
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }

  // Submits one command buffer and waits for it (used by uploads, downloads and Recording::run).
  void submit_and_wait(VkCommandBuffer cmd) const;

  // Messages the validation layer produced so far (warnings and errors); tests require this to stay empty.
  std::vector<std::string> validation_messages() const;
  void clear_validation_messages();

 private:
  void release();  // destroys every handle made so far (also on a constructor that failed half-way)
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                          VkDebugUtilsMessageTypeFlagsEXT,
                                                          const VkDebugUtilsMessengerCallbackDataEXT*, void*);

  bool validation_ = false;
  bool profile_ = false;
  bool force_staging_ = false;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  mutable std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

}  // namespace sppnet::rt
