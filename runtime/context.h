#pragma once
// The Vulkan instance, the chosen physical device, its compute queue and the objects every kernel shares
// (command pool, pipeline cache). One Context per process is the usual case; tests make several.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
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
  bool int64 = false;  // shaderInt64 (enabled when there): batch norm's apply passes then store 32 bytes at once
  bool is_cpu() const { return type == "CPU"; }
};

struct ContextOptions {
  std::optional<uint32_t> device;  // index into list_devices(); default: $SPPNET_DEVICE, else the first GPU
  bool validation = false;         // also on when $SPPNET_VALIDATION=1
  bool profile = false;            // timestamp queries around every dispatch (also $SPPNET_PROFILE=1)
  // Never map buffers, always copy through staging (a discrete GPU's path, so that CI tests it on lavapipe); also
  // on when $SPPNET_FORCE_STAGING=1.
  bool force_staging = false;
  // Device memory this process may hold per heap, in bytes (0: no cap of its own; else $SPPNET_MEMORY_BUDGET, bytes
  // with an optional K, M or G suffix, binary). The tighter of it and the driver's budget is the budget.
  uint64_t memory_budget = 0;
};

// Device memory is exhausted, or a buffer would run past its heap's budget: the message names the buffer, the size
// asked for and the budget (a std::length_error, like a buffer past maxStorageBufferRange: a batch too large).
class DeviceMemoryExhausted : public std::length_error {
 public:
  using std::length_error::length_error;
};

// Where a storage buffer's memory comes from.
struct BufferMemory {
  uint32_t type = 0;    // memory type index
  bool mapped = false;  // mapped for direct host reads and writes (else uploads and downloads go through staging)
};

// Storage buffers take device-local memory on the largest device-local heap. They are mapped where a type there is
// also host-visible and coherent (lavapipe, unified memory, resizable BAR); on a discrete GPU without resizable BAR
// the host-visible device-local memory is a separate small heap (the 256 MiB BAR window), so they take the large
// heap and copy through staging. `force_staging` never maps. Throws VulkanError when no allowed type is device-local.
BufferMemory choose_buffer_memory(const VkPhysicalDeviceMemoryProperties& memory, uint32_t type_bits,
                                  bool force_staging);

// One heap's device memory as the budget check sees it.
struct HeapBudget {
  uint32_t heap = 0;
  uint64_t size = 0;    // the heap's size
  uint64_t budget = 0;  // what this process may hold (0: not known, only the heap size)
  uint64_t used = 0;    // held now: VK_EXT_memory_budget's usage where present (at least what this Context holds)
  std::string source;   // what set the budget: "VK_EXT_memory_budget", "SPPNET_MEMORY_BUDGET", or empty (not known)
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
  BufferMemory buffer_memory(uint32_t type_bits) const {
    return choose_buffer_memory(memory_, type_bits, force_staging_);
  }

  // Device memory budgets. With VK_EXT_memory_budget the driver's budget and usage of the heap, capped by
  // memory_budget; without it only a cap is a budget (lavapipe, for one, allocates past its reported heap size).
  bool memory_budget_extension() const { return memory_budget_ext_; }
  HeapBudget heap_budget(uint32_t heap) const;
  // Counts `bytes` of memory type `type` as held by `what` (e.g. "buffer 'h6'"), after checking them against the
  // heap's budget (or, where none is known, its size): throws DeviceMemoryExhausted. release_memory gives them back.
  void reserve_memory(uint32_t type, uint64_t bytes, const std::string& what);
  void release_memory(uint32_t type, uint64_t bytes);
  // The error for an allocation the driver refused, with what this process holds.
  DeviceMemoryExhausted memory_refused(uint32_t type, uint64_t bytes, const std::string& what, VkResult result) const;

  // Submits one command buffer and waits for it (used by uploads, downloads and Recording::run).
  void submit_and_wait(VkCommandBuffer cmd) const;

  // Messages the validation layer produced so far (warnings and errors); tests require this to stay empty.
  std::vector<std::string> validation_messages() const;
  void clear_validation_messages();

 private:
  void release();  // destroys every handle made so far (also on a constructor that failed half-way)
  HeapBudget budget_of(uint32_t heap) const;  // memory_mutex_ held
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                          VkDebugUtilsMessageTypeFlagsEXT,
                                                          const VkDebugUtilsMessengerCallbackDataEXT*, void*);

  bool validation_ = false;
  bool profile_ = false;
  bool force_staging_ = false;
  bool memory_budget_ext_ = false;
  uint64_t memory_cap_ = 0;
  PFN_vkGetPhysicalDeviceMemoryProperties2 get_memory_properties2_ = nullptr;
  mutable std::mutex memory_mutex_;
  std::vector<uint64_t> heap_held_;  // bytes of device memory this Context's buffers hold, per heap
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
