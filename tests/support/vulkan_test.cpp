#include "tests/support/vulkan_test.h"

#include <memory>

namespace sppnet::test {

rt::Context& context() {
  static std::unique_ptr<rt::Context> ctx = [] {
    rt::ContextOptions o;
    o.validation = true;
    o.profile = true;
    return std::make_unique<rt::Context>(o);
  }();
  return *ctx;
}

}  // namespace sppnet::test
