// shaders/relu_backward.comp and dropout.comp against their CPU twins in net/reference/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "net/elementwise.h"
#include "net/reference/dropout.h"
#include "net/reference/relu.h"
#include "net/step_state.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using Elementwise = VulkanTest;

TEST_F(Elementwise, ReluBackwardMatchesTwinInPlace) {
  const uint32_t n = 1001;
  auto y = random_vector<float>(n, 1), dy = random_vector<float>(n, 2);
  for (float& v : y) v = std::max(v, 0.f);  // a ReLU output: about half exact zeros
  std::vector<float> want(n);
  net::reference::relu_backward<float>(n, y.data(), dy.data(), want.data());
  rt::Buffer Y = device_copy(ctx, y, "y"), DY = device_copy(ctx, dy, "dy");
  net::Elementwise ops(ctx);
  rt::Recording rec(ctx);
  ops.relu_backward(rec, n, Y, DY, DY);  // dx aliases dy, as the trainer uses it
  rec.run();
  EXPECT_EQ(host_copy(DY, n), want);
}

TEST_F(Elementwise, DropoutMaskIsBitExactAndAdvancesWithTheStep) {
  const uint32_t n = 4099, seed = 1234;
  const float p = 0.5f;
  auto x = random_vector<float>(n, 3, 0.5f, 2.0f);  // never zero, so a zero output means "dropped"
  rt::Buffer X = device_copy(ctx, x, "x"), Y(ctx, n * 4, "y"), state(ctx, sizeof(net::StepState), "state");
  net::Elementwise ops(ctx);
  rt::Recording rec(ctx);
  ops.dropout(rec, n, X, Y, state, seed, p);
  rec.finish();
  for (uint32_t step : {1u, 2u, 77u}) {
    net::StepState s;
    s.step = step;
    state.upload(&s, sizeof s);
    rec.run();  // the same recording, a new mask per step
    auto got = host_copy(Y, n);
    std::vector<float> want(n);
    net::reference::dropout_forward<float>(n, x.data(), seed, step, p, want.data());
    size_t kept = 0;
    for (uint32_t i = 0; i < n; ++i) {
      ASSERT_EQ(got[i] == 0.f, want[i] == 0.f) << "mask differs at " << i << " in step " << step;
      EXPECT_NEAR(got[i], want[i], 1e-6f * std::fabs(want[i]));
      kept += got[i] != 0.f;
    }
    EXPECT_NEAR(double(kept) / n, 1.0 - p, 0.05);
  }
  EXPECT_THROW(ops.dropout(rec, n, X, Y, state, seed, 1.0f), std::invalid_argument);
}

// A data-parallel rank holds a slice of the global batch: with its offset, its mask is that slice of the global
// mask, on the device and in the twin.
TEST_F(Elementwise, DropoutWithAnOffsetIsTheSliceOfTheWholeMask) {
  const uint32_t n = 1031, slice = 300, offset = 517, seed = 99, step = 4;
  const float p = 0.3f;
  auto x = random_vector<float>(n, 8, 0.5f, 2.0f);
  std::vector<float> whole(n), part(slice);
  net::reference::dropout_forward<float>(n, x.data(), seed, step, p, whole.data());
  net::reference::dropout_forward<float>(slice, x.data() + offset, seed, step, p, part.data(), offset);
  EXPECT_TRUE(std::equal(part.begin(), part.end(), whole.begin() + offset));
  std::vector<float> x_slice(x.begin() + offset, x.begin() + offset + slice);
  rt::Buffer X = device_copy(ctx, x_slice, "x"), Y(ctx, slice * 4, "y"), state(ctx, sizeof(net::StepState), "state");
  net::StepState s;
  s.step = step;
  state.upload(&s, sizeof s);
  net::Elementwise ops(ctx);
  rt::Recording rec(ctx);
  ops.dropout(rec, slice, X, Y, state, seed, p, offset);
  rec.run();
  const auto got = host_copy(Y, slice);
  size_t differing = 0;
  for (uint32_t i = 0; i < slice; ++i) {
    ASSERT_EQ(got[i] == 0.f, part[i] == 0.f) << "mask differs at " << i;
    EXPECT_NEAR(got[i], part[i], 1e-6f * std::fabs(part[i]));
  }
  // Without the offset the slice would draw another mask.
  for (uint32_t i = 0; i < slice; ++i)
    differing += net::reference::dropout_keep(seed, step, i, p) != net::reference::dropout_keep(seed, step, offset + i, p);
  EXPECT_GT(differing, slice / 10);
}

}  // namespace
}  // namespace sppnet::test
