// shaders/pose_loss.comp against net/reference/pose_loss.h (in double): loss terms and all four gradients, both
// norms, batches smaller and larger than the workgroup.
#include <gtest/gtest.h>

#include <cmath>

#include "net/pose_loss.h"
#include "net/reference/pose_loss.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using PoseLossKernels = VulkanTest;

void check(rt::Context& ctx, uint32_t batch, net::LossNorm norm, uint32_t seed, net::LossShare share = {}) {
  auto t = random_vector<float>(batch * 4, seed, -5.f, 5.f), q = random_vector<float>(batch * 4, seed + 1),
       t_gt = random_vector<float>(batch * 4, seed + 2, -5.f, 5.f), q_gt = random_vector<float>(batch * 4, seed + 3);
  for (uint32_t b = 0; b < batch; ++b) {
    float n = 0;
    for (int i = 0; i < 4; ++i) n += q_gt[b * 4 + i] * q_gt[b * 4 + i];
    for (int i = 0; i < 4; ++i) q_gt[b * 4 + i] /= std::sqrt(n);
  }
  const float s_t = 0.3f, s_q = -3.0f;
  // The twin takes tight batch × 3 translations.
  std::vector<double> t3(batch * 3), tg3(batch * 3), qd(q.begin(), q.end()), qgd(q_gt.begin(), q_gt.end());
  for (uint32_t b = 0; b < batch; ++b)
    for (int i = 0; i < 3; ++i) t3[b * 3 + i] = t[b * 4 + i], tg3[b * 3 + i] = t_gt[b * 4 + i];
  std::vector<double> dt(batch * 3), dq(batch * 4);
  double ds_t = 0, ds_q = 0;
  auto want = net::reference::pose_loss<double>(
      batch, t3.data(), qd.data(), tg3.data(), qgd.data(), s_t, s_q,
      norm == net::LossNorm::L1 ? net::reference::PoseNorm::L1 : net::reference::PoseNorm::L2, dt.data(), dq.data(),
      &ds_t, &ds_q, share.global_batch, share.adds_constants);

  auto up = [&](const std::vector<float>& v, const char* name) {
    rt::Buffer b(ctx, v.size() * 4, name);
    b.upload(std::span<const float>(v));
    return b;
  };
  rt::Buffer T = up(t, "t"), Q = up(q, "q"), TG = up(t_gt, "t_gt"), QG = up(q_gt, "q_gt"),
             S = up({9.f, 9.f, s_t, s_q}, "s"), DT(ctx, batch * 16, "dt"), DQ(ctx, batch * 16, "dq"),
             DS = up({7.f, 7.f, 7.f, 7.f}, "ds"), L(ctx, 12, "loss");
  net::PoseLossKernel kernel(ctx);
  rt::Recording rec(ctx);
  kernel.record(rec, batch, {&T, &Q, &TG, &QG, &S, &DT, &DQ, &DS, &L, 2, 1}, norm, share);
  rec.run();
  std::vector<float> loss(3), gdt(batch * 4), gdq(batch * 4), gds(4);
  L.download(std::span<float>(loss));
  DT.download(std::span<float>(gdt));
  DQ.download(std::span<float>(gdq));
  DS.download(std::span<float>(gds));
  EXPECT_NEAR(loss[0], want.loss, 1e-5 * std::max(1.0, std::fabs(want.loss)));
  EXPECT_NEAR(loss[1], want.t_term, 1e-5 * want.t_term);
  EXPECT_NEAR(loss[2], want.q_term, 1e-5 * want.q_term);
  EXPECT_EQ(gds[0], 7.f);  // untouched outside ds_off
  EXPECT_NEAR(gds[1], ds_t, 1e-5);
  EXPECT_NEAR(gds[2], ds_q, 1e-5);
  double scale_t = 0, scale_q = 0;
  for (double v : dt) scale_t = std::max(scale_t, std::fabs(v));
  for (double v : dq) scale_q = std::max(scale_q, std::fabs(v));
  for (uint32_t b = 0; b < batch; ++b) {
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(gdt[b * 4 + i], dt[b * 3 + i], 1e-5 * scale_t) << b;
    ASSERT_EQ(gdt[b * 4 + 3], 0.f);
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(gdq[b * 4 + i], dq[b * 4 + i], 1e-5 * scale_q) << b;
  }
}

TEST_F(PoseLossKernels, MatchesTwinWithL2) {
  check(ctx, 300, net::LossNorm::L2, 1);  // the paper's batch: more views than invocations
  check(ctx, 7, net::LossNorm::L2, 2);
}

TEST_F(PoseLossKernels, MatchesTwinWithL1) { check(ctx, 300, net::LossNorm::L1, 3); }

// A data-parallel rank's share: normalised by the global batch, with and without the constant terms.
TEST_F(PoseLossKernels, MatchesTwinAsAShareOfAGlobalBatch) {
  check(ctx, 120, net::LossNorm::L2, 4, {300, false});
  check(ctx, 180, net::LossNorm::L2, 5, {300, true});
  net::PoseLossKernel kernel(ctx);
  rt::Buffer b(ctx, 64, "b");
  rt::Recording rec(ctx);
  EXPECT_THROW(kernel.record(rec, 8, {&b, &b, &b, &b, &b, &b, &b, &b, &b, 0, 0}, net::LossNorm::L2, {4, true}),
               std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test
