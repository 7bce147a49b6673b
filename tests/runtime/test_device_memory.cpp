// Where buffers' memory comes from and how much of it they may take: the memory-type choice on the heap layouts of
// a discrete GPU with and without resizable BAR and of unified memory, the budget check and its message, and the
// environment variables that force the staging path and cap the budget (so CI tests both on lavapipe).
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::test {
namespace {

constexpr VkMemoryPropertyFlags kLocal = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
constexpr VkMemoryPropertyFlags kHost = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
constexpr uint64_t kGiB = 1ull << 30, kMiB = 1ull << 20;

struct Heap {
  uint64_t size;
  bool device_local;
};
struct Type {
  VkMemoryPropertyFlags flags;
  uint32_t heap;
};

VkPhysicalDeviceMemoryProperties memory(std::initializer_list<Heap> heaps, std::initializer_list<Type> types) {
  VkPhysicalDeviceMemoryProperties m{};
  for (const Heap& h : heaps)
    m.memoryHeaps[m.memoryHeapCount++] = {h.size, h.device_local ? VkMemoryHeapFlags(VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) : 0};
  for (const Type& t : types) m.memoryTypes[m.memoryTypeCount++] = {t.flags, t.heap};
  return m;
}

// A discrete GPU without resizable BAR: 8 GiB of VRAM, a 256 MiB host-visible window into it, system memory.
TEST(BufferMemory, DiscreteGpuWithoutResizableBarStagesFromTheLargeHeap) {
  const auto m = memory({{8 * kGiB, true}, {256 * kMiB, true}, {16 * kGiB, false}},
                        {{kLocal, 0}, {kLocal | kHost, 1}, {kHost, 2}, {kHost | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, 2}});
  const rt::BufferMemory b = rt::choose_buffer_memory(m, 0xF, false);
  EXPECT_EQ(b.type, 0u);
  EXPECT_FALSE(b.mapped);
}

// With resizable BAR the whole VRAM heap is host-visible: mapped, unless staging is forced.
TEST(BufferMemory, ResizableBarMapsUnlessStagingIsForced) {
  const auto m = memory({{8 * kGiB, true}, {16 * kGiB, false}}, {{kLocal, 0}, {kLocal | kHost, 0}, {kHost, 1}});
  rt::BufferMemory b = rt::choose_buffer_memory(m, 0x7, false);
  EXPECT_EQ(b.type, 1u);
  EXPECT_TRUE(b.mapped);
  b = rt::choose_buffer_memory(m, 0x7, true);
  EXPECT_EQ(b.type, 0u) << "staged buffers keep off the host-visible types where they can";
  EXPECT_FALSE(b.mapped);
  b = rt::choose_buffer_memory(m, 0x5, false);  // the buffer may not use type 1
  EXPECT_EQ(b.type, 0u);
  EXPECT_FALSE(b.mapped);
}

// Unified memory (integrated GPUs, lavapipe): one heap, every type host-visible.
TEST(BufferMemory, UnifiedMemoryMapsItsOnlyHeap) {
  const auto m = memory({{2 * kGiB, true}}, {{kLocal | kHost | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, 0}});
  rt::BufferMemory b = rt::choose_buffer_memory(m, 0x1, false);
  EXPECT_EQ(b.type, 0u);
  EXPECT_TRUE(b.mapped);
  b = rt::choose_buffer_memory(m, 0x1, true);
  EXPECT_EQ(b.type, 0u);
  EXPECT_FALSE(b.mapped);
}

TEST(BufferMemory, NoDeviceLocalTypeIsAnError) {
  const auto m = memory({{16 * kGiB, false}}, {{kHost, 0}});
  EXPECT_THROW(rt::choose_buffer_memory(m, 0x1, false), rt::VulkanError);
}

// Sets an environment variable for one scope, restoring what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

rt::ContextOptions validated() {
  rt::ContextOptions o;
  o.validation = true;
  return o;
}

// A budget refuses the buffer that would run past it, before the driver is asked, with a message naming the
// buffer, the size asked for and the budget; freed and moved buffers give their memory back exactly once.
TEST(DeviceMemoryBudget, RefusesABufferPastTheBudgetByName) {
  rt::ContextOptions o = validated();
  o.memory_budget = kMiB;
  rt::Context ctx(o);
  {
    std::optional<rt::Buffer> first;
    first.emplace(ctx, 600 * 1024, "first");
    const uint32_t heap = ctx.memory_properties().memoryTypes[ctx.buffer_memory(~0u).type].heapIndex;
    const rt::HeapBudget b = ctx.heap_budget(heap);
    EXPECT_EQ(b.budget, kMiB);
    EXPECT_EQ(b.source, "SPPNET_MEMORY_BUDGET");
    EXPECT_GE(b.used, 600u * 1024);
    try {
      rt::Buffer second(ctx, 600 * 1024, "second");
      FAIL() << "a buffer past the budget was allocated";
    } catch (const rt::DeviceMemoryExhausted& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("buffer 'second' needs 614400 bytes"), std::string::npos) << m;
      EXPECT_NE(m.find("of its 1.0 MiB budget (SPPNET_MEMORY_BUDGET"), std::string::npos) << m;
    }
    rt::Buffer moved(std::move(*first));
    first.reset();
    EXPECT_GE(ctx.heap_budget(heap).used, 600u * 1024) << "the moved-to buffer still holds the memory";
  }
  rt::Buffer again(ctx, 600 * 1024, "again");  // everything above was given back
  EXPECT_TRUE(ctx.validation_messages().empty());
}

TEST(DeviceMemoryBudget, EnvironmentCapsTheBudget) {
  ScopedEnv cap("SPPNET_MEMORY_BUDGET", "512K");
  rt::Context ctx(validated());
  const uint32_t heap = ctx.memory_properties().memoryTypes[ctx.buffer_memory(~0u).type].heapIndex;
  EXPECT_EQ(ctx.heap_budget(heap).budget, 512u * 1024);
  EXPECT_THROW(rt::Buffer(ctx, 768 * 1024, "large"), rt::DeviceMemoryExhausted);
  rt::Buffer fits(ctx, 256 * 1024, "fits");
}

TEST(DeviceMemoryBudget, BadEnvironmentValueIsNamed) {
  for (const char* bad : {"12X", "0", "-5M", "M"}) {
    ScopedEnv cap("SPPNET_MEMORY_BUDGET", bad);
    try {
      rt::Context ctx(validated());
      ADD_FAILURE() << "SPPNET_MEMORY_BUDGET='" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("SPPNET_MEMORY_BUDGET='" + std::string(bad) + "'"), std::string::npos)
          << e.what();
    }
  }
}

// SPPNET_FORCE_STAGING=1 takes the discrete-GPU path on any device: nothing is mapped, data still round-trips.
TEST(DeviceMemoryStaging, EnvironmentForcesStaging) {
  ScopedEnv force("SPPNET_FORCE_STAGING", "1");
  rt::Context ctx(validated());
  EXPECT_TRUE(ctx.force_staging());
  rt::Buffer b(ctx, 64, "staged");
  EXPECT_FALSE(b.host_mapped());
  const float in[4] = {1.f, -2.f, 3.5f, 0.25f};
  float out[4] = {};
  b.upload(in, sizeof in, 16);
  b.download(out, sizeof out, 16);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], in[i]);
  EXPECT_TRUE(ctx.validation_messages().empty());
}

}  // namespace
}  // namespace sppnet::test
