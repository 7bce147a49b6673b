// net/reference/dropout.h: pinned hash values (the GLSL port must reproduce them), the keep rate, determinism,
// fresh masks per step and seed, and forward/backward sharing one mask.
#include <gtest/gtest.h>

#include <cmath>

#include "net/reference/dropout.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

// Values computed independently (Python, 32-bit wrap-around arithmetic).
TEST(ReferenceDropout, HashIsLowbias32) {
  EXPECT_EQ(ref::hash32(0u), 0u);
  EXPECT_EQ(ref::hash32(1u), 0x688990c0u);
  EXPECT_EQ(ref::hash32(2u), 0xd1132181u);
  EXPECT_EQ(ref::hash32(12345u), 0x912efcf7u);
  EXPECT_EQ(ref::hash32(0xdeadbeefu), 0xe628c683u);
}

// u = (h >> 8) / 2^24 for (seed, step, index) = (7, 1, 0): 0.32746…, (7, 1, 1): 0.94987…, (7, 2, 1): 0.61299…,
// (0, 0, 0): exactly 0.
TEST(ReferenceDropout, KeepDecisionsArePinned) {
  EXPECT_TRUE(ref::dropout_keep(7, 1, 0, 0.30f));
  EXPECT_FALSE(ref::dropout_keep(7, 1, 0, 0.33f));
  EXPECT_TRUE(ref::dropout_keep(7, 1, 1, 0.5f));
  EXPECT_FALSE(ref::dropout_keep(7, 1, 1, 0.95f));
  EXPECT_TRUE(ref::dropout_keep(7, 2, 1, 0.5f));
  EXPECT_FALSE(ref::dropout_keep(7, 2, 1, 0.62f));
  EXPECT_TRUE(ref::dropout_keep(0, 0, 0, 0.0f));  // p = 0 keeps everything, u = 0 included
  EXPECT_FALSE(ref::dropout_keep(0, 0, 0, 1e-7f));
}

TEST(ReferenceDropout, KeepRateIsOneMinusP) {
  const uint32_t n = 100000;
  for (float p : {0.1f, 0.5f, 0.8f}) {
    uint32_t kept = 0;
    for (uint32_t i = 0; i < n; ++i) kept += ref::dropout_keep(1234, 5, i, p);
    // Binomial standard deviation ≤ 0.0016 at n = 1e5: 0.01 is over six of them.
    EXPECT_NEAR(double(kept) / n, 1.0 - p, 0.01) << "p = " << p;
  }
  for (uint32_t i = 0; i < 1000; ++i) {
    EXPECT_TRUE(ref::dropout_keep(1, 1, i, 0.0f));
    EXPECT_FALSE(ref::dropout_keep(1, 1, i, 1.0f));
  }
}

TEST(ReferenceDropout, DeterministicAndFreshPerStepAndSeed) {
  const size_t n = 4096;
  const float p = 0.5f;
  auto x = random_vector<double>(n, 31, 0.5, 1.5);  // never zero, so y == 0 means dropped
  std::vector<double> a(n), b(n), other_step(n), other_seed(n);
  ref::dropout_forward(n, x.data(), 99, 3, p, a.data());
  ref::dropout_forward(n, x.data(), 99, 3, p, b.data());
  ref::dropout_forward(n, x.data(), 99, 4, p, other_step.data());
  ref::dropout_forward(n, x.data(), 100, 3, p, other_seed.data());
  EXPECT_EQ(a, b);
  size_t diff_step = 0, diff_seed = 0;
  for (size_t i = 0; i < n; ++i) {
    diff_step += (a[i] == 0) != (other_step[i] == 0);
    diff_seed += (a[i] == 0) != (other_seed[i] == 0);
  }
  // Independent masks differ in 2p(1 − p) = half the units.
  EXPECT_NEAR(double(diff_step) / n, 0.5, 0.05);
  EXPECT_NEAR(double(diff_seed) / n, 0.5, 0.05);
}

TEST(ReferenceDropout, BackwardUsesTheForwardMask) {
  const size_t n = 1000;
  const float p = 0.3f;
  auto x = random_vector<double>(n, 32, 0.5, 1.5), dy = random_vector<double>(n, 33, 0.5, 1.5);
  std::vector<double> y(n), dx(n);
  ref::dropout_forward(n, x.data(), 5, 8, p, y.data());
  ref::dropout_backward(n, dy.data(), 5, 8, p, dx.data());
  const double scale = 1.0 / (1.0 - double(p));
  for (size_t i = 0; i < n; ++i) {
    if (y[i] == 0) {
      EXPECT_EQ(dx[i], 0.0) << i;
    } else {
      EXPECT_NEAR(y[i], x[i] * scale, 1e-12) << i;
      EXPECT_NEAR(dx[i], dy[i] * scale, 1e-12) << i;
    }
  }
}

}  // namespace
}  // namespace sppnet::test
