// Its own binary: the loader must not have been opened by any earlier test in the process.
#include <gtest/gtest.h>

#include <cstdlib>

#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::test {
namespace {

TEST(RuntimeErrors, MissingLoaderGivesInstallAdvice) {
  // Runs in its own process under CTest, so the loader has not been opened yet.
  setenv("SPPNET_VULKAN_LOADER", "libvulkan-that-does-not-exist.so", 1);
  try {
    rt::Context c;
    FAIL() << "a Context was made without a loader";
  } catch (const rt::VulkanUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("apt-get install"), std::string::npos) << e.what();
  }
  unsetenv("SPPNET_VULKAN_LOADER");
}

}  // namespace
}  // namespace sppnet::test
