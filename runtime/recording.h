#pragma once
// A command buffer recorded once and submitted many times: dispatches, compute→compute barriers, buffer fills.
// With Context profiling on, every dispatch is bracketed by timestamp queries and timings() reports the last run.
#include <array>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "runtime/vulkan_api.h"

namespace sppnet::rt {

class Buffer;
class Context;
class Kernel;

// Workgroups for `invocations` threads of a 1-D problem in groups of `local`: spread over y when x would pass
// 65535 (Vulkan's guaranteed maximum per dimension); shaders index with flat_invocation() (shaders/common.glsl).
std::array<uint32_t, 3> groups_for(uint64_t invocations, uint32_t local);

struct Timing {
  std::string label;
  double ms = 0;
};

class Recording {
 public:
  explicit Recording(Context& ctx);
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

  // One dispatch of `kernel` over `groups` workgroups; `buffers` bind to 0..n-1 in order.
  void dispatch(const Kernel& kernel, std::span<const Buffer* const> buffers, const void* push, uint32_t push_bytes,
                std::array<uint32_t, 3> groups, std::string label = {});
  void dispatch(const Kernel& kernel, std::initializer_list<const Buffer*> buffers, const void* push,
                uint32_t push_bytes, std::array<uint32_t, 3> groups, std::string label = {}) {
    dispatch(kernel, std::span<const Buffer* const>(buffers.begin(), buffers.size()), push, push_bytes, groups,
             std::move(label));
  }
  template <class Push>
  void dispatch(const Kernel& kernel, std::initializer_list<const Buffer*> buffers, const Push& push,
                std::array<uint32_t, 3> groups, std::string label = {}) {
    dispatch(kernel, buffers, &push, sizeof(Push), groups, std::move(label));
  }
  template <class Push>
  void dispatch(const Kernel& kernel, std::span<const Buffer* const> buffers, const Push& push,
                std::array<uint32_t, 3> groups, std::string label = {}) {
    dispatch(kernel, buffers, &push, sizeof(Push), groups, std::move(label));
  }

  void barrier();                              // later dispatches see all earlier shader and transfer writes
  void fill(const Buffer& buffer, uint32_t value);  // whole buffer = value (0 for zeros), then a barrier
  void fill(const Buffer& buffer, uint32_t value, uint64_t bytes);  // its first `bytes` (a multiple of 4) only
  void finish();                               // ends recording (run() calls it if needed)
  void run();                                  // submit and wait; may be called any number of times

  size_t dispatch_count() const { return labels_.size(); }
  std::vector<Timing> timings() const;         // per dispatch of the last run(); empty unless profiling

 private:
  void release();
  VkDescriptorSet allocate_set(const Kernel& kernel);
  uint32_t next_query();

  Context* ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  bool finished_ = false;
  bool ran_ = false;
  std::vector<VkDescriptorPool> pools_;
  uint32_t sets_in_pool_ = 0;
  std::vector<VkQueryPool> query_pools_;
  uint32_t queries_ = 0;
  std::vector<std::string> labels_;
};

}  // namespace sppnet::rt
