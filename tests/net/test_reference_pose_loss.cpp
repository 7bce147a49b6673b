// net/reference/pose_loss.h: hand-computed values, all four gradients against finite differences for both norms,
// and finite gradients at a zero residual.
#include <gtest/gtest.h>

#include <cmath>

#include "net/reference/pose_loss.h"
#include "tests/support/gradcheck.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;
using ref::PoseNorm;

TEST(ReferencePoseLoss, HandComputedValues) {
  // One view: t − t_gt = (3, 4, 0); q = 2·q_gt, so q/‖q‖ = q_gt exactly.
  const double t[] = {3, 4, 0}, t_gt[] = {0, 0, 0}, q[] = {2, 0, 0, 0}, q_gt[] = {1, 0, 0, 0};
  auto l2 = ref::pose_loss<double>(1, t, q, t_gt, q_gt, 0.0, -3.0, PoseNorm::L2, nullptr, nullptr, nullptr,
                                   nullptr);
  EXPECT_DOUBLE_EQ(l2.t_term, 5.0);
  EXPECT_DOUBLE_EQ(l2.q_term, 0.0);
  EXPECT_DOUBLE_EQ(l2.loss, 5.0 + 0.0 + 0.0 - 3.0);
  auto l1 = ref::pose_loss<double>(1, t, q, t_gt, q_gt, 0.0, -3.0, PoseNorm::L1, nullptr, nullptr, nullptr,
                                   nullptr);
  EXPECT_DOUBLE_EQ(l1.t_term, 7.0);
  EXPECT_DOUBLE_EQ(l1.loss, 7.0 - 3.0);

  // Two views, the batch mean and the weights: q = (0, 1, 0, 0) against (1, 0, 0, 0) is √2 (L2) or 2 (L1) away.
  const double t2[] = {1, 0, 0, 0, 0, 0}, tg2[] = {0, 0, 0, 0, 0, 0};
  const double q2[] = {0, 1, 0, 0, 1, 0, 0, 0}, qg2[] = {1, 0, 0, 0, 1, 0, 0, 0};
  double ds_t = 0, ds_q = 0;
  auto b = ref::pose_loss<double>(2, t2, q2, tg2, qg2, std::log(2.0), 1.0, PoseNorm::L2, nullptr, nullptr, &ds_t,
                                  &ds_q);
  EXPECT_DOUBLE_EQ(b.t_term, 0.5);
  EXPECT_DOUBLE_EQ(b.q_term, std::sqrt(2.0) / 2);
  EXPECT_NEAR(b.loss, 0.5 * 0.5 + std::log(2.0) + std::exp(-1.0) * std::sqrt(2.0) / 2 + 1.0, 1e-15);
  EXPECT_NEAR(ds_t, 1.0 - 0.25, 1e-15);
  EXPECT_NEAR(ds_q, 1.0 - std::exp(-1.0) * std::sqrt(2.0) / 2, 1e-15);
}

void check_gradients(PoseNorm norm, uint32_t seed) {
  const size_t batch = 4;
  auto t = random_vector<double>(batch * 3, seed), t_gt = random_vector<double>(batch * 3, seed + 1);
  auto q = random_vector<double>(batch * 4, seed + 2), q_gt = random_vector<double>(batch * 4, seed + 3);
  for (size_t b = 0; b < batch; ++b) {
    double n = 0;
    for (int i = 0; i < 4; ++i) n += q_gt[b * 4 + i] * q_gt[b * 4 + i];
    for (int i = 0; i < 4; ++i) q_gt[b * 4 + i] /= std::sqrt(n);
  }
  std::vector<double> s = {0.3, -2.5};  // s_t, s_q
  auto objective = [&] {
    return ref::pose_loss<double>(batch, t.data(), q.data(), t_gt.data(), q_gt.data(), s[0], s[1], norm, nullptr,
                                  nullptr, nullptr, nullptr)
        .loss;
  };
  std::vector<double> dt(batch * 3), dq(batch * 4), ds(2);
  ref::pose_loss<double>(batch, t.data(), q.data(), t_gt.data(), q_gt.data(), s[0], s[1], norm, dt.data(),
                         dq.data(), &ds[0], &ds[1]);
  expect_gradient_near(dt, numeric_gradient(t, objective), "dt");
  expect_gradient_near(dq, numeric_gradient(q, objective), "dq");
  expect_gradient_near(ds, numeric_gradient(s, objective), "ds");
}

// The shares of a global batch (data-parallel ranks) add up to its loss and gradients; only one adds constants.
TEST(ReferencePoseLoss, SharesOfABatchAddUpToIt) {
  const size_t batch = 9, first = 4;
  auto t = random_vector<double>(batch * 3, 61), q = random_vector<double>(batch * 4, 62),
       tg = random_vector<double>(batch * 3, 63), qg = random_vector<double>(batch * 4, 64);
  std::vector<double> dt(batch * 3), dq(batch * 4), part_dt(batch * 3), part_dq(batch * 4);
  double ds_t = 0, ds_q = 0, a_t = 0, a_q = 0, b_t = 0, b_q = 0;
  const auto whole = ref::pose_loss<double>(batch, t.data(), q.data(), tg.data(), qg.data(), 0.2, -2.0, PoseNorm::L2,
                                            dt.data(), dq.data(), &ds_t, &ds_q);
  const auto a = ref::pose_loss<double>(first, t.data(), q.data(), tg.data(), qg.data(), 0.2, -2.0, PoseNorm::L2,
                                        part_dt.data(), part_dq.data(), &a_t, &a_q, batch, true);
  const auto b = ref::pose_loss<double>(batch - first, t.data() + first * 3, q.data() + first * 4, tg.data() + first * 3,
                                        qg.data() + first * 4, 0.2, -2.0, PoseNorm::L2, part_dt.data() + first * 3,
                                        part_dq.data() + first * 4, &b_t, &b_q, batch, false);
  EXPECT_NEAR(a.loss + b.loss, whole.loss, 1e-12);
  EXPECT_NEAR(a.t_term + b.t_term, whole.t_term, 1e-12);
  EXPECT_NEAR(a.q_term + b.q_term, whole.q_term, 1e-12);
  EXPECT_NEAR(a_t + b_t, ds_t, 1e-12);
  EXPECT_NEAR(a_q + b_q, ds_q, 1e-12);
  for (size_t i = 0; i < dt.size(); ++i) EXPECT_NEAR(part_dt[i], dt[i], 1e-15);
  for (size_t i = 0; i < dq.size(); ++i) EXPECT_NEAR(part_dq[i], dq[i], 1e-15);
}

TEST(ReferencePoseLoss, GradientsMatchFiniteDifferencesL2) { check_gradients(PoseNorm::L2, 41); }
TEST(ReferencePoseLoss, GradientsMatchFiniteDifferencesL1) { check_gradients(PoseNorm::L1, 51); }

TEST(ReferencePoseLoss, ZeroResidualHasFiniteZeroGradient) {
  for (PoseNorm norm : {PoseNorm::L2, PoseNorm::L1}) {
    const float t[] = {1, 2, 3}, q[] = {0, 0, 3, 0}, q_gt[] = {0, 0, 1, 0};
    float dt[3], dq[4], ds_t, ds_q;
    auto l = ref::pose_loss<float>(1, t, q, t, q_gt, 0.0f, -3.0f, norm, dt, dq, &ds_t, &ds_q);
    EXPECT_EQ(l.t_term, 0.0);
    EXPECT_EQ(l.q_term, 0.0);
    for (float g : dt) EXPECT_EQ(g, 0.0f);
    for (float g : dq) EXPECT_EQ(g, 0.0f);
    EXPECT_EQ(ds_t, 1.0f);
    EXPECT_EQ(ds_q, 1.0f);
  }
}

}  // namespace
}  // namespace sppnet::test
