// shaders/adam.comp (net/adam.h) against its CPU twin net/reference/adam.h over several steps, the L2 weight decay
// large enough to matter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "net/adam.h"
#include "net/reference/adam.h"
#include "net/step_state.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using Adam = VulkanTest;

// One group (777) and several, with a ragged last one (5 000: each invocation updates 16 elements, 64 apart, so a
// group covers 1 024). The buffers hold 37 floats more than n: the kernel must leave them alone.
TEST_F(Adam, FollowsTwinOverSeveralSteps) {
  for (const uint32_t n : {777u, 5000u}) {
    const uint32_t tail = 37, size = n + tail;
    auto w = random_vector<float>(size, 4), m = random_vector<float>(size, 5, -0.1f, 0.1f),
         v = random_vector<float>(size, 6, 0.f, 0.01f);
    const std::vector<float> w0 = w, m0 = m, v0 = v;
    rt::Buffer W = device_copy(ctx, w, "w"), M = device_copy(ctx, m, "m"), V = device_copy(ctx, v, "v"),
               G(ctx, size * 4, "g"), state(ctx, sizeof(net::StepState), "state");
    net::AdamSettings settings;
    settings.weight_decay = 1e-2f;  // large enough to matter in the comparison
    net::Adam adam(ctx);
    rt::Recording rec(ctx);
    adam.step(rec, n, W, G, M, V, state, settings);
    net::reference::AdamParams ref;
    ref.weight_decay = settings.weight_decay;
    for (uint32_t step = 1; step <= 3; ++step) {
      auto g = random_vector<float>(size, 10 + step);
      G.upload(std::span<const float>(g));
      net::StepState s;
      s.step = step;
      s.lr = ref.lr = 1e-2f / float(step);
      state.upload(&s, sizeof s);
      rec.run();
      net::reference::adam_step<float>(n, w.data(), g.data(), m.data(), v.data(), ref, step);
    }
    auto gw = host_copy(W, size), gm = host_copy(M, size), gv = host_copy(V, size);
    for (uint32_t i = 0; i < n; ++i) {
      ASSERT_NEAR(gw[i], w[i], 1e-5f * std::max(1.f, std::fabs(w[i]))) << "n " << n << ", element " << i;
      ASSERT_NEAR(gm[i], m[i], 1e-6f) << "n " << n << ", element " << i;
      ASSERT_NEAR(gv[i], v[i], 1e-6f * std::max(1.f, v[i])) << "n " << n << ", element " << i;
    }
    for (uint32_t i = n; i < size; ++i) {
      ASSERT_EQ(gw[i], w0[i]) << "n " << n << ": element " << i << " past the end was written";
      ASSERT_EQ(gm[i], m0[i]) << "n " << n << ": element " << i << " past the end was written";
      ASSERT_EQ(gv[i], v0[i]) << "n " << n << ": element " << i << " past the end was written";
    }
  }
}

}  // namespace
}  // namespace sppnet::test
