// net/reference/relu.h: the backward against finite differences of the forward, and its convention at 0.
#include <gtest/gtest.h>

#include "net/reference/relu.h"
#include "tests/support/gradcheck.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

TEST(ReferenceRelu, BackwardMatchesFiniteDifferences) {
  const size_t n = 257;
  auto x = random_vector<double>(n, 11);
  // Keep inputs clear of the kink so the difference step never crosses it.
  for (double& v : x)
    if (std::fabs(v) < 1e-2) v = v < 0 ? -0.5 : 0.5;
  const auto r = random_vector<double>(n, 12);
  std::vector<double> y(n), dx(n);
  auto objective = [&] {
    ref::relu_forward(n, x.data(), y.data());
    double s = 0;
    for (size_t i = 0; i < n; ++i) s += r[i] * y[i];
    return s;
  };
  objective();
  ref::relu_backward(n, y.data(), r.data(), dx.data());
  expect_gradient_near(dx, numeric_gradient(x, objective), "dx");
}

TEST(ReferenceRelu, ZeroOutputGetsNoGradient) {
  const float y[] = {0.0f, 2.0f, 0.0f, 1e-30f}, dy[] = {1.0f, 2.0f, 3.0f, 4.0f};
  float dx[4];
  ref::relu_backward(4, y, dy, dx);
  EXPECT_EQ(dx[0], 0.0f);
  EXPECT_EQ(dx[1], 2.0f);
  EXPECT_EQ(dx[2], 0.0f);
  EXPECT_EQ(dx[3], 4.0f);
}

}  // namespace
}  // namespace sppnet::test
