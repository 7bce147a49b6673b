// net/reference/adam.h: two steps against values worked out by hand, eps and weight decay where they matter, and
// the float twin against the double one.
#include <gtest/gtest.h>

#include "net/reference/adam.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

// Dyadic settings so every intermediate is exact: lr = 1/8, β1 = 1/2, β2 = 3/4, eps = 0, wd = 1/4.
//   element 0: w = 2,  g = 1/2 → g' = 1,  m = 1/2, v = 1/4, m̂ = 1, v̂ = 1      → w = 2 − 1/8 = 1.875
//              g = −1.46875 → g' = −1,   m = −1/4, v = 7/16, m̂ = −1/3, v̂ = 1 → w = 1.875 + 1/24
//   element 1: w = −4, g = 3 → g' = 2,   m = 1, v = 1, m̂ = 2, v̂ = 4          → w = −4 − 1/8 = −4.125
//              g = −0.96875 → g' = −2,   m = −1/2, v = 7/4, m̂ = −2/3, v̂ = 4  → w = −4.125 + 1/24
TEST(ReferenceAdam, TwoStepsByHand) {
  ref::AdamParams p;
  p.lr = 0.125f, p.beta1 = 0.5f, p.beta2 = 0.75f, p.eps = 0.0f, p.weight_decay = 0.25f;
  std::vector<double> w = {2.0, -4.0}, m(2, 0.0), v(2, 0.0);
  const std::vector<double> g1 = {0.5, 3.0}, g2 = {-1.46875, -0.96875};
  ref::adam_step(2, w.data(), g1.data(), m.data(), v.data(), p, 1);
  EXPECT_DOUBLE_EQ(w[0], 1.875);
  EXPECT_DOUBLE_EQ(w[1], -4.125);
  EXPECT_DOUBLE_EQ(m[0], 0.5);
  EXPECT_DOUBLE_EQ(v[1], 1.0);
  ref::adam_step(2, w.data(), g2.data(), m.data(), v.data(), p, 2);
  EXPECT_DOUBLE_EQ(m[0], -0.25);
  EXPECT_DOUBLE_EQ(v[0], 0.4375);
  EXPECT_DOUBLE_EQ(m[1], -0.5);
  EXPECT_DOUBLE_EQ(v[1], 1.75);
  EXPECT_NEAR(w[0], 1.875 + 1.0 / 24, 1e-15);
  EXPECT_NEAR(w[1], -4.125 + 1.0 / 24, 1e-15);
}

// The peer's settings; at w = 0 weight decay drops out, and a gradient of eps size moves w by lr/2, not lr.
TEST(ReferenceAdam, DefaultsAndEps) {
  const ref::AdamParams p;
  EXPECT_EQ(p.lr, 1e-3f);
  EXPECT_EQ(p.beta1, 0.9f);
  EXPECT_EQ(p.beta2, 0.999f);
  EXPECT_EQ(p.eps, 1e-8f);
  EXPECT_EQ(p.weight_decay, 1e-5f);
  double w = 0, m = 0, v = 0;
  const double g = double(p.eps);
  ref::adam_step(1, &w, &g, &m, &v, p, 1);
  EXPECT_NEAR(w, -double(p.lr) / 2, 1e-9);
  // A large gradient: the first step is lr·sign(g) whatever its size.
  double w2 = 0, m2 = 0, v2 = 0, g2 = -250.0;
  ref::adam_step(1, &w2, &g2, &m2, &v2, p, 1);
  EXPECT_NEAR(w2, double(p.lr), 1e-12);
}

// With g = 0, weight decay alone pulls w towards 0 (L2 through the gradient, not decoupled).
TEST(ReferenceAdam, WeightDecayActsThroughTheGradient) {
  ref::AdamParams p;
  p.weight_decay = 0.5f;
  double w = 3.0, m = 0, v = 0, g = 0;
  ref::adam_step(1, &w, &g, &m, &v, p, 1);
  EXPECT_NEAR(m, 0.1 * 1.5, 1e-7);  // (1 − β1)·wd·w, β1 = 0.9f
  EXPECT_NEAR(w, 3.0 - double(p.lr), 1e-9);
}

TEST(ReferenceAdam, FloatTwinAgreesWithDouble) {
  const size_t n = 64;
  const ref::AdamParams p;
  auto wd = random_vector<double>(n, 61), gd = random_vector<double>(n, 62);
  std::vector<float> wf(wd.begin(), wd.end()), gf(gd.begin(), gd.end());
  std::vector<double> md(n, 0.0), vd(n, 0.0);
  std::vector<float> mf(n, 0.0f), vf(n, 0.0f);
  for (uint32_t step = 1; step <= 5; ++step) {
    ref::adam_step(n, wd.data(), gd.data(), md.data(), vd.data(), p, step);
    ref::adam_step(n, wf.data(), gf.data(), mf.data(), vf.data(), p, step);
  }
  for (size_t i = 0; i < n; ++i) EXPECT_NEAR(wf[i], wd[i], 1e-6) << i;
}

}  // namespace
}  // namespace sppnet::test
