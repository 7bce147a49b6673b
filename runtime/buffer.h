#pragma once
// A storage buffer in device-local memory on the device's main heap. Where that memory is also host-visible
// (lavapipe, unified memory, resizable BAR) it is mapped once and read and written directly; elsewhere (a discrete
// GPU whose only host-visible device-local memory is the small BAR window), and whenever staging is forced
// ($SPPNET_FORCE_STAGING=1), uploads and downloads go through a temporary staging buffer. Its size is checked
// against the heap's budget before allocating (Context::reserve_memory): too large a batch fails with a
// DeviceMemoryExhausted naming the buffer, the size asked for and the budget.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "runtime/vulkan_api.h"

namespace sppnet::rt {

class Context;

class Buffer {
 public:
  // `name` appears in errors (e.g. a size over maxStorageBufferRange).
  Buffer(Context& ctx, size_t bytes, std::string name = "buffer");
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  size_t bytes() const { return bytes_; }
  const std::string& name() const { return name_; }
  VkBuffer handle() const { return buffer_; }
  bool host_mapped() const { return mapped_ != nullptr; }
  // The whole buffer as a texel buffer of vec4 (RGBA32F), uniform or storage (the buffer allows both), made on first
  // use. llvmpipe loads texels with plain vector gathers, far cheaper than its per-lane loop for storage-buffer loads
  // (BENCHMARKS.md).
  VkBufferView vec4_view() const;

  void upload(const void* data, size_t bytes, size_t offset = 0);
  void download(void* data, size_t bytes, size_t offset = 0) const;

  template <class T>
  void upload(std::span<const T> values, size_t offset_elems = 0) {
    upload(values.data(), values.size_bytes(), offset_elems * sizeof(T));
  }
  template <class T>
  void download(std::span<T> values, size_t offset_elems = 0) const {
    download(values.data(), values.size_bytes(), offset_elems * sizeof(T));
  }

 private:
  void check_range(size_t bytes, size_t offset, const char* what) const;
  void copy_via_staging(const void* src, void* dst, size_t bytes, size_t offset) const;
  void release();

  Context* ctx_ = nullptr;
  std::string name_;
  size_t bytes_ = 0;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  void* mapped_ = nullptr;
  mutable VkBufferView view_ = VK_NULL_HANDLE;
  uint32_t memory_type_ = 0;
  uint64_t held_ = 0;  // bytes counted against the context's budget (Context::reserve_memory)
};

}  // namespace sppnet::rt
