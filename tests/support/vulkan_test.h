#pragma once
// Every Vulkan test runs with the Khronos validation layer; a validation message fails the test that caused it.
#include <gtest/gtest.h>

#include <algorithm>
#include <span>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/context.h"

namespace sppnet::test {

// One validated Context per test binary (device from $SPPNET_DEVICE, else the default choice).
rt::Context& context();

class VulkanTest : public ::testing::Test {
 protected:
  rt::Context& ctx = context();
  void SetUp() override { ctx.clear_validation_messages(); }
  void TearDown() override {
    for (const std::string& m : ctx.validation_messages()) ADD_FAILURE() << "validation: " << m;
  }
};

// A device buffer holding `v` (at least one float, so that an empty input still binds).
inline rt::Buffer device_copy(rt::Context& ctx, const std::vector<float>& v, const char* name) {
  rt::Buffer b(ctx, std::max<size_t>(v.size(), 1) * 4, name);
  if (!v.empty()) b.upload(std::span<const float>(v));
  return b;
}

// The first `n` floats of a device buffer.
inline std::vector<float> host_copy(const rt::Buffer& b, size_t n) {
  std::vector<float> v(n);
  b.download(std::span<float>(v));
  return v;
}

}  // namespace sppnet::test
