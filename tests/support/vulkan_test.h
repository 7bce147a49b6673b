#pragma once
// Every Vulkan test runs with the Khronos validation layer; a validation message fails the test that caused it.
#include <gtest/gtest.h>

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

}  // namespace sppnet::test
