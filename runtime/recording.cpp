#include "runtime/recording.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/kernel.h"

namespace sppnet::rt {
namespace {
constexpr uint32_t kSetsPerPool = 64;
constexpr uint32_t kBuffersPerSet = 16;
constexpr uint32_t kQueriesPerPool = 256;

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src, VkPipelineStageFlags dst_stage,
                    VkAccessFlags dst) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = src;
  b.dstAccessMask = dst;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}
}  // namespace

std::array<uint32_t, 3> groups_for(uint64_t invocations, uint32_t local) {
  uint64_t groups = std::max<uint64_t>(1, (invocations + local - 1) / local);
  constexpr uint64_t kMaxX = 65535;
  if (groups <= kMaxX) return {uint32_t(groups), 1, 1};
  uint64_t y = (groups + kMaxX - 1) / kMaxX;
  return {uint32_t((groups + y - 1) / y), uint32_t(y), 1};
}

Recording::Recording(Context& ctx) : ctx_(&ctx) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  try {
    check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  } catch (...) {
    release();
    throw;
  }
}

Recording::~Recording() { release(); }

void Recording::release() {
  VkDevice dev = ctx_->device();
  if (cmd_) vkFreeCommandBuffers(dev, ctx_->command_pool(), 1, &cmd_);
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(dev, p, nullptr);
  for (VkQueryPool q : query_pools_) vkDestroyQueryPool(dev, q, nullptr);
  cmd_ = VK_NULL_HANDLE;
  pools_.clear();
  query_pools_.clear();
}

VkDescriptorSet Recording::allocate_set(const Kernel& kernel) {
  if (kernel.buffer_count() > kBuffersPerSet)
    throw std::invalid_argument("kernel '" + kernel.name() + "' binds more than 16 buffers");
  if (pools_.empty() || sets_in_pool_ == kSetsPerPool) {
    VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * kBuffersPerSet},
                                     {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * kBuffersPerSet},
                                     {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, kSetsPerPool * kBuffersPerSet}};
    VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pci.maxSets = kSetsPerPool;
    pci.poolSizeCount = 3;
    pci.pPoolSizes = sizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    check(vkCreateDescriptorPool(ctx_->device(), &pci, nullptr, &pool), "vkCreateDescriptorPool");
    pools_.push_back(pool);
    sets_in_pool_ = 0;
  }
  VkDescriptorSetLayout layout = kernel.set_layout();
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pools_.back();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  check(vkAllocateDescriptorSets(ctx_->device(), &ai, &set), "vkAllocateDescriptorSets");
  ++sets_in_pool_;
  return set;
}

uint32_t Recording::next_query() {
  if (queries_ % kQueriesPerPool == 0) {
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qci.queryCount = kQueriesPerPool;
    VkQueryPool pool = VK_NULL_HANDLE;
    check(vkCreateQueryPool(ctx_->device(), &qci, nullptr, &pool), "vkCreateQueryPool");
    query_pools_.push_back(pool);
    vkCmdResetQueryPool(cmd_, pool, 0, kQueriesPerPool);
  }
  return queries_++;
}

void Recording::dispatch(const Kernel& kernel, std::span<const Buffer* const> buffers, const void* push,
                         uint32_t push_bytes, std::array<uint32_t, 3> groups, std::string label) {
  if (finished_) throw std::logic_error("Recording::dispatch after finish()");
  if (buffers.size() != kernel.buffer_count())
    throw std::invalid_argument("kernel '" + kernel.name() + "' takes " + std::to_string(kernel.buffer_count()) +
                                " buffers, given " + std::to_string(buffers.size()));
  if (push_bytes != kernel.push_bytes())
    throw std::invalid_argument("kernel '" + kernel.name() + "' takes " + std::to_string(kernel.push_bytes()) +
                                " push-constant bytes, given " + std::to_string(push_bytes));
  for (uint32_t g : groups)
    if (g == 0 || g > ctx_->info().max_workgroup_count_x)
      throw std::invalid_argument("kernel '" + kernel.name() + "': workgroup count " + std::to_string(g) +
                                  " outside 1.." + std::to_string(ctx_->info().max_workgroup_count_x));

  VkDescriptorSet set = allocate_set(kernel);
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkBufferView> views(buffers.size());
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  uint32_t i = 0;
  for (const Buffer* b : buffers) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = kernel.descriptor_type(i);
    if (writes[i].descriptorType != VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) {
      views[i] = b->vec4_view();
      writes[i].pTexelBufferView = &views[i];
    } else {
      infos[i] = {b->handle(), 0, VK_WHOLE_SIZE};
      writes[i].pBufferInfo = &infos[i];
    }
    ++i;
  }
  vkUpdateDescriptorSets(ctx_->device(), uint32_t(writes.size()), writes.data(), 0, nullptr);

  bool timed = ctx_->profiling();
  uint32_t q0 = timed ? next_query() : 0;
  uint32_t q1 = timed ? next_query() : 0;
  if (timed) vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, query_pools_[q0 / kQueriesPerPool], q0 % kQueriesPerPool);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.pipeline());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1, &set, 0, nullptr);
  if (push_bytes) vkCmdPushConstants(cmd_, kernel.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  vkCmdDispatch(cmd_, groups[0], groups[1], groups[2]);
  if (timed) vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, query_pools_[q1 / kQueriesPerPool], q1 % kQueriesPerPool);
  labels_.push_back(label.empty() ? kernel.name() : std::move(label));
}

void Recording::barrier() {
  if (finished_) throw std::logic_error("Recording::barrier after finish()");
  memory_barrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

void Recording::fill(const Buffer& buffer, uint32_t value) { fill(buffer, value, buffer.bytes()); }

void Recording::fill(const Buffer& buffer, uint32_t value, uint64_t bytes) {
  if (finished_) throw std::logic_error("Recording::fill after finish()");
  if (bytes % 4 || bytes > buffer.bytes())
    throw std::invalid_argument("Recording::fill: " + std::to_string(bytes) + " bytes of buffer '" + buffer.name() +
                                "' (" + std::to_string(buffer.bytes()) + " bytes; a multiple of 4 is needed)");
  if (bytes) vkCmdFillBuffer(cmd_, buffer.handle(), 0, bytes == buffer.bytes() ? VK_WHOLE_SIZE : bytes, value);
  barrier();
}

void Recording::finish() {
  if (finished_) return;
  // Results are read by the host after the fence: make shader writes visible to it.
  memory_barrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                 VK_ACCESS_HOST_READ_BIT);
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  finished_ = true;
}

void Recording::run() {
  finish();
  ctx_->submit_and_wait(cmd_);
  ran_ = true;
}

std::vector<Timing> Recording::timings() const {
  std::vector<Timing> out;
  if (!ctx_->profiling() || !ran_) return out;
  std::vector<uint64_t> stamps(queries_);
  for (uint32_t p = 0; p < query_pools_.size(); ++p) {
    uint32_t first = p * kQueriesPerPool;
    uint32_t count = std::min(kQueriesPerPool, queries_ - first);
    check(vkGetQueryPoolResults(ctx_->device(), query_pools_[p], 0, count, count * sizeof(uint64_t),
                                stamps.data() + first, sizeof(uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
  }
  const double ns = ctx_->info().timestamp_period_ns;
  for (size_t i = 0; i < labels_.size(); ++i)
    out.push_back({labels_[i], double(stamps[2 * i + 1] - stamps[2 * i]) * ns * 1e-6});
  return out;
}

}  // namespace sppnet::rt
