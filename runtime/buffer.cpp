#include "runtime/buffer.h"

#include <cstring>
#include <stdexcept>
#include <utility>

#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::rt {
namespace {

// Texel views of either kind (rt::KernelDesc's texel_bindings and image_bindings) need their usage bit.
constexpr VkBufferUsageFlags kUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                      VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                      VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr size_t kTexel = 16;  // one RGBA32F texel: buffers are allocated in whole texels

struct RawBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkMemoryPropertyFlags flags = 0;
};

RawBuffer make_buffer(const Context& ctx, size_t bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags required,
                      VkMemoryPropertyFlags preferred) {
  RawBuffer raw;
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = bytes;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(ctx.device(), &bci, nullptr, &raw.buffer), "vkCreateBuffer");
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(ctx.device(), raw.buffer, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  try {
    mai.memoryTypeIndex = ctx.memory_type(req.memoryTypeBits, required, preferred);
    check(vkAllocateMemory(ctx.device(), &mai, nullptr, &raw.memory), "vkAllocateMemory");
  } catch (...) {
    vkDestroyBuffer(ctx.device(), raw.buffer, nullptr);
    throw;
  }
  check(vkBindBufferMemory(ctx.device(), raw.buffer, raw.memory, 0), "vkBindBufferMemory");
  raw.flags = ctx.memory_properties().memoryTypes[mai.memoryTypeIndex].propertyFlags;
  return raw;
}

void destroy(const Context& ctx, RawBuffer& raw) {
  if (raw.buffer) vkDestroyBuffer(ctx.device(), raw.buffer, nullptr);
  if (raw.memory) vkFreeMemory(ctx.device(), raw.memory, nullptr);
  raw = {};
}

}  // namespace

Buffer::Buffer(Context& ctx, size_t bytes, std::string name) : ctx_(&ctx), name_(std::move(name)), bytes_(bytes) {
  if (bytes == 0) throw std::invalid_argument("buffer '" + name_ + "': size 0");
  if (bytes > ctx.info().max_storage_buffer_range)
    throw DeviceMemoryExhausted("buffer '" + name_ + "' needs " + std::to_string(bytes) + " bytes, over the " +
                                std::to_string(ctx.info().max_storage_buffer_range) +
                                "-byte maxStorageBufferRange of '" + ctx.info().name +
                                "': use a smaller batch or width");
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = (bytes + kTexel - 1) / kTexel * kTexel;
  bci.usage = kUsage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(ctx.device(), &bci, nullptr, &buffer_), "vkCreateBuffer");
  try {
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
    // Device-local memory on the device's main heap, mapped only where that memory is host-visible
    // (Context::buffer_memory); its budget is checked before the driver is asked.
    const BufferMemory choice = ctx.buffer_memory(req.memoryTypeBits);
    const std::string what = "buffer '" + name_ + "'";
    ctx.reserve_memory(choice.type, req.size, what);
    memory_type_ = choice.type;
    held_ = req.size;
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = choice.type;
    const VkResult r = vkAllocateMemory(ctx.device(), &mai, nullptr, &memory_);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
      throw ctx.memory_refused(choice.type, req.size, what, r);
    check(r, "vkAllocateMemory");
    check(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0), "vkBindBufferMemory");
    if (choice.mapped) check(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

VkBufferView Buffer::vec4_view() const {
  if (!view_) {
    uint64_t texels = (bytes_ + kTexel - 1) / kTexel;
    if (texels > ctx_->info().max_texel_buffer_elements)
      throw std::length_error("buffer '" + name_ + "' holds " + std::to_string(texels) + " texels, over the " +
                              std::to_string(ctx_->info().max_texel_buffer_elements) +
                              " maxTexelBufferElements of '" + ctx_->info().name + "'");
    VkBufferViewCreateInfo vci{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    vci.buffer = buffer_;
    vci.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    vci.offset = 0;
    vci.range = texels * kTexel;
    check(vkCreateBufferView(ctx_->device(), &vci, nullptr, &view_), "vkCreateBufferView");
  }
  return view_;
}

void Buffer::release() {
  if (!ctx_) return;
  if (view_) vkDestroyBufferView(ctx_->device(), view_, nullptr);
  view_ = VK_NULL_HANDLE;
  if (mapped_) vkUnmapMemory(ctx_->device(), memory_);
  RawBuffer raw{buffer_, memory_, 0};
  destroy(*ctx_, raw);
  if (held_) ctx_->release_memory(memory_type_, held_);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  held_ = 0;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    name_ = std::move(o.name_);
    bytes_ = std::exchange(o.bytes_, 0);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    mapped_ = std::exchange(o.mapped_, nullptr);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    memory_type_ = o.memory_type_;
    held_ = std::exchange(o.held_, 0);
  }
  return *this;
}

void Buffer::check_range(size_t bytes, size_t offset, const char* what) const {
  if (offset > bytes_ || bytes > bytes_ - offset)
    throw std::out_of_range(std::string(what) + " of " + std::to_string(bytes) + " bytes at offset " +
                            std::to_string(offset) + " runs past the end of buffer '" + name_ + "' (" +
                            std::to_string(bytes_) + " bytes)");
}

void Buffer::upload(const void* data, size_t bytes, size_t offset) {
  check_range(bytes, offset, "upload");
  if (bytes == 0) return;
  if (mapped_)
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
  else
    copy_via_staging(data, nullptr, bytes, offset);
}

void Buffer::download(void* data, size_t bytes, size_t offset) const {
  check_range(bytes, offset, "download");
  if (bytes == 0) return;
  if (mapped_)
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
  else
    copy_via_staging(nullptr, data, bytes, offset);
}

// One of src (upload) or dst (download) is set; the copy runs on the queue and is waited for.
void Buffer::copy_via_staging(const void* src, void* dst, size_t bytes, size_t offset) const {
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  RawBuffer staging = make_buffer(*ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  host, VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  try {
    void* p = nullptr;
    check(vkMapMemory(ctx_->device(), staging.memory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory(staging)");
    if (src) std::memcpy(p, src, bytes);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = ctx_->command_pool();
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(ctx_->device(), &ai, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    VkBufferCopy region{src ? 0 : offset, src ? offset : 0, bytes};
    if (src)
      vkCmdCopyBuffer(cmd, staging.buffer, buffer_, 1, &region);
    else
      vkCmdCopyBuffer(cmd, buffer_, staging.buffer, 1, &region);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    ctx_->submit_and_wait(cmd);
    if (dst) std::memcpy(dst, p, bytes);
    vkUnmapMemory(ctx_->device(), staging.memory);
  } catch (...) {
    if (cmd) vkFreeCommandBuffers(ctx_->device(), ctx_->command_pool(), 1, &cmd);
    destroy(*ctx_, staging);
    throw;
  }
  vkFreeCommandBuffers(ctx_->device(), ctx_->command_pool(), 1, &cmd);
  destroy(*ctx_, staging);
}

}  // namespace sppnet::rt
