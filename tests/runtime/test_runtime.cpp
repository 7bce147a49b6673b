// The runtime on its own: devices, buffers, kernels with push and specialization constants, recordings replayed,
// timestamps, and the errors a caller gets for misuse.
#include <gtest/gtest.h>

#include <cstring>

#include "runtime/buffer.h"
#include "runtime/error.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"
#include "runtime/recording_chain.h"
#include "runtime/shaders.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

struct AddPush {
  uint32_t n;
  float a;
};

rt::KernelDesc add_kernel(float scale = 1.0f) {
  return {"selftest_add", 2, 0, sizeof(AddPush), {{0, 64}, {1, rt::spec_float(scale)}}};
}

using Runtime = VulkanTest;

TEST_F(Runtime, ListsAtLeastOneDeviceWithSaneLimits) {
  auto devices = rt::Context::list_devices();
  ASSERT_FALSE(devices.empty());
  const rt::DeviceInfo& d = ctx.info();
  EXPECT_FALSE(d.name.empty());
  EXPECT_GE(d.max_storage_buffer_range, 1u << 27);  // 128 MiB is Vulkan's minimum
  EXPECT_GE(d.max_push_constants, 128u);
  EXPECT_GT(d.subgroup_size, 0u);
}

TEST_F(Runtime, BufferRoundTripIsExact) {
  auto data = random_vector<float>(1000, 1);
  rt::Buffer buf(ctx, data.size() * 4, "roundtrip");
  buf.upload(std::span<const float>(data));
  std::vector<float> back(data.size());
  buf.download(std::span<float>(back));
  EXPECT_EQ(0, std::memcmp(data.data(), back.data(), data.size() * 4));
  // Partial upload at an offset leaves the rest untouched.
  std::vector<float> two{5.f, 6.f};
  buf.upload(std::span<const float>(two), 10);
  buf.download(std::span<float>(back));
  EXPECT_EQ(back[9], data[9]);
  EXPECT_EQ(back[10], 5.f);
  EXPECT_EQ(back[11], 6.f);
  EXPECT_EQ(back[12], data[12]);
}

TEST(RuntimeStaging, UploadsAndDownloadsThroughStagingBuffers) {
  // The path a discrete GPU takes (device-local memory the host cannot map), forced on any device.
  rt::ContextOptions o;
  o.validation = true;
  o.force_staging = true;
  rt::Context staged(o);
  auto data = random_vector<float>(777, 9);
  rt::Buffer buf(staged, data.size() * 4, "staged");
  EXPECT_FALSE(buf.host_mapped());
  buf.upload(std::span<const float>(data));
  std::vector<float> part(5);
  buf.download(std::span<float>(part), 100);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(part[i], data[100 + i]);
  std::vector<float> back(data.size());
  buf.download(std::span<float>(back));
  EXPECT_EQ(back, data);
  EXPECT_TRUE(staged.validation_messages().empty());
  staged.clear_validation_messages();
}

TEST_F(Runtime, BufferMisuseIsReported) {
  rt::Buffer buf(ctx, 16, "small");
  std::vector<float> five(5);
  EXPECT_THROW(buf.upload(std::span<const float>(five)), std::out_of_range);
  EXPECT_THROW(buf.download(std::span<float>(five)), std::out_of_range);
  EXPECT_THROW(rt::Buffer(ctx, 0, "empty"), std::invalid_argument);
  try {
    rt::Buffer huge(ctx, ctx.info().max_storage_buffer_range + 4, "huge");
    FAIL() << "a buffer over maxStorageBufferRange was accepted";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("huge"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
  }
}

TEST_F(Runtime, KernelUsesPushAndSpecializationConstants) {
  const uint32_t n = 1000;  // not a multiple of the workgroup size
  auto x = random_vector<float>(n, 2), y = random_vector<float>(n, 3);
  rt::Buffer X(ctx, n * 4, "x"), Y(ctx, n * 4, "y");
  X.upload(std::span<const float>(x));
  Y.upload(std::span<const float>(y));
  rt::Kernel k(ctx, add_kernel(2.0f));
  rt::Recording rec(ctx);
  rec.dispatch(k, {&X, &Y}, AddPush{n, 0.5f}, {(n + 63) / 64, 1, 1});
  rec.run();
  std::vector<float> out(n);
  Y.download(std::span<float>(out));
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(out[i], 2.0f * 0.5f * x[i] + y[i]) << i;
}

TEST_F(Runtime, RecordingReplaysAndBarriersOrderDispatches) {
  const uint32_t n = 256;
  auto x = random_vector<float>(n, 4);
  rt::Buffer X(ctx, n * 4, "x"), Y(ctx, n * 4, "y");
  X.upload(std::span<const float>(x));
  rt::Kernel k(ctx, add_kernel());
  rt::Recording rec(ctx);
  rec.fill(Y, 0);
  rec.dispatch(k, {&X, &Y}, AddPush{n, 1.0f}, {n / 64, 1, 1}, "first");
  rec.barrier();
  rec.dispatch(k, {&X, &Y}, AddPush{n, 2.0f}, {n / 64, 1, 1}, "second");
  for (int run = 0; run < 3; ++run) rec.run();  // each run starts from zeros (fill is recorded)
  std::vector<float> out(n);
  Y.download(std::span<float>(out));
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(out[i], 3.0f * x[i]) << i;
  EXPECT_EQ(rec.dispatch_count(), 2u);
  if (ctx.profiling()) {
    auto t = rec.timings();
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].label, "first");
    EXPECT_EQ(t[1].label, "second");
    EXPECT_GE(t[0].ms, 0.0);
  }
  EXPECT_THROW(rec.barrier(), std::logic_error);  // finished recordings are immutable
}

// A chain's host step sees the device writes before its cut, and the recording after it sees the host's writes.
TEST_F(Runtime, RecordingChainRunsHostStepsBetweenItsRecordings) {
  const uint32_t n = 128;
  auto x = random_vector<float>(n, 5);
  rt::Buffer X(ctx, n * 4, "x"), Y(ctx, n * 4, "y");
  X.upload(std::span<const float>(x));
  rt::Kernel k(ctx, add_kernel());
  rt::RecordingChain chain(ctx);
  chain.current().fill(Y, 0);
  chain.current().dispatch(k, {&X, &Y}, AddPush{n, 1.0f}, {n / 64, 1, 1}, "first");
  int steps = 0;
  chain.cut([&] {  // y = x on the device; the host doubles it
    std::vector<float> y(n);
    Y.download(std::span<float>(y));
    for (float& v : y) v *= 2;
    Y.upload(std::span<const float>(y));
    ++steps;
  });
  chain.current().dispatch(k, {&X, &Y}, AddPush{n, 1.0f}, {n / 64, 1, 1}, "second");
  for (int run = 0; run < 2; ++run) chain.run();
  std::vector<float> out(n);
  Y.download(std::span<float>(out));
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(out[i], 3.0f * x[i]) << i;
  EXPECT_EQ(steps, 2);
  EXPECT_EQ(chain.cuts(), 1u);
  EXPECT_EQ(chain.dispatch_count(), 2u);
  if (ctx.profiling()) EXPECT_EQ(chain.timings().size(), 2u);
}

TEST_F(Runtime, PartialFillLeavesTheRestAlone) {
  const uint32_t n = 64;
  rt::Buffer Y(ctx, n * 4, "y");
  std::vector<float> ones(n, 1.f);
  Y.upload(std::span<const float>(ones));
  rt::Recording rec(ctx);
  rec.fill(Y, 0, 40 * 4);
  EXPECT_THROW(rec.fill(Y, 0, 6), std::invalid_argument);            // not a multiple of 4
  EXPECT_THROW(rec.fill(Y, 0, (n + 4) * 4), std::invalid_argument);  // past the end
  rec.run();
  std::vector<float> out(n);
  Y.download(std::span<float>(out));
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], i < 40 ? 0.f : 1.f) << i;
}

TEST_F(Runtime, MisuseOfKernelsIsReported) {
  rt::Buffer X(ctx, 64, "x");
  rt::Kernel k(ctx, add_kernel());
  rt::Recording rec(ctx);
  EXPECT_THROW(rec.dispatch(k, {&X}, AddPush{16, 1.f}, {1, 1, 1}), std::invalid_argument);       // 1 of 2 buffers
  EXPECT_THROW(rec.dispatch(k, {&X, &X}, uint32_t(3), {1, 1, 1}), std::invalid_argument);         // push size
  EXPECT_THROW(rec.dispatch(k, {&X, &X}, AddPush{16, 1.f}, {0, 1, 1}), std::invalid_argument);   // no groups
  EXPECT_THROW(rt::shader("no_such_kernel"), std::out_of_range);
  EXPECT_THROW(rt::Kernel(ctx, rt::KernelDesc{"no_such_kernel", 1, 0, 0, {}}), std::out_of_range);
  EXPECT_THROW(rt::Kernel(ctx, rt::KernelDesc{"selftest_add", 2, 0b01, 0, {}, 0b11}), std::invalid_argument);
}

TEST_F(Runtime, ValidationMessagesAreCollected) {
  // Proves the messenger this suite relies on works: a message injected through VK_EXT_debug_utils is seen.
  ASSERT_TRUE(ctx.validation_enabled());
  auto submit = reinterpret_cast<PFN_vkSubmitDebugUtilsMessageEXT>(
      vkGetInstanceProcAddr(ctx.instance(), "vkSubmitDebugUtilsMessageEXT"));
  ASSERT_NE(submit, nullptr);
  VkDebugUtilsMessengerCallbackDataEXT data{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CALLBACK_DATA_EXT};
  data.pMessage = "injected by test";
  submit(ctx.instance(), VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT,
         &data);
  auto messages = ctx.validation_messages();
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0], "injected by test");
  ctx.clear_validation_messages();
}

}  // namespace
}  // namespace sppnet::test
