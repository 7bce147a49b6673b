// The whole SPP-Net on the device: its gradient against finite differences of its own loss, independence of the
// batch split, and a real learning test (a tiny model overfits a handful of views).
#include <gtest/gtest.h>

#include <cmath>

#include "net/network.h"
#include "net/reference/network_reference.h"
#include "tests/support/random.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using Network = VulkanTest;

net::NetworkOptions tiny(uint32_t batch) {
  net::NetworkOptions o;
  o.config.grid = 16;
  o.config.parameter_multiplier = 1.0 / 16;  // a quarter of every channel count
  o.batch = batch;
  o.seed = 5;
  return o;
}

TEST_F(Network, GradientMatchesFiniteDifferencesOfTheLoss) {
  net::NetworkOptions o = tiny(3);
  net::Network net(ctx, o);
  Batch b = random_batch(o.batch, o.config.grid, 1);
  net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
  rt::RecordingChain& forward = net.recording(net::Network::Pass::TrainLoss);
  net.recording(net::Network::Pass::TrainGradients).run();
  const std::vector<float> grad = net.download_gradients(), w0 = net.download_parameters();

  // A spread of parameters: first and last convolutions, a batch-norm γ and β, fc6, both heads, s_T and s_q.
  const net::ParameterLayout& L = net.layout();
  std::vector<std::pair<std::string, uint32_t>> probes = {
      {"conv0/1 W", L.layer("conv0/1").weight + 5},  {"conv0/4 W", L.layer("conv0/4").weight + 17},
      {"conv1/2 b", L.layer("conv1/2").bias + 3},    {"conv2/4 W", L.layer("conv2/4").weight + 2},
      {"conv1/3 γ", L.layer("conv1/3").gamma + 1},   {"conv0/2 β", L.layer("conv0/2").beta + 4},
      {"fc6 W", L.layer("fc6").weight + 100},        {"fc7 b", L.layer("fc7").bias + 7},
      {"fc8_q W", L.layer("fc8_q").weight + 33},     {"pose_t W", L.layer("pose_t").weight + 1},
      {"pose_q b", L.layer("pose_q").bias + 2},      {"s_T", L.log_vars},
      {"s_q", L.log_vars + 1}};
  int checked = 0;
  for (auto& [name, at] : probes) {
    const float eps = 2e-3f * std::max(1.f, std::fabs(w0[at]));
    auto loss_at = [&](float value) {
      std::vector<float> w = w0;
      w[at] = value;
      net.upload_parameters(w);
      forward.run();
      return double(net.download_loss().loss);
    };
    const double fd = (loss_at(w0[at] + eps) - loss_at(w0[at] - eps)) / (2.0 * eps);
    EXPECT_NEAR(grad[at], fd, 0.03 * std::fabs(fd) + 2e-3) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 13);
  net.upload_parameters(w0);
}

TEST_F(Network, SplittingTheBatchIntoPartsChangesNothing) {
  net::NetworkOptions whole = tiny(4), split = tiny(4);
  split.max_part_views = 1;  // four parts of one view each
  Batch b = random_batch(4, 16, 2);
  std::vector<float> g[2];
  float loss[2];
  for (int i = 0; i < 2; ++i) {
    net::Network net(ctx, i ? split : whole);
    net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
    net.recording(net::Network::Pass::TrainGradients).run();
    g[i] = net.download_gradients();
    loss[i] = net.download_loss().loss;
  }
  EXPECT_NEAR(loss[0], loss[1], 1e-5 * std::fabs(loss[0]));
  double num = 0, den = 0;
  for (size_t i = 0; i < g[0].size(); ++i) {
    num = std::max(num, double(std::fabs(g[0][i] - g[1][i])));
    den = std::max(den, double(std::fabs(g[0][i])));
  }
  EXPECT_LE(num / den, 1e-4);
}

double max_relative_difference(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 1e-30;
  for (size_t i = 0; i < a.size(); ++i) {
    num = std::max(num, double(std::fabs(a[i] - b[i])));
    den = std::max(den, double(std::fabs(b[i])));
  }
  return num / den;
}

// Max |a − b| over [from, from + n), relative to the largest |b| there.
template <class B>  // float (another network) or double (the reference)
double group_difference(const std::vector<float>& a, const std::vector<B>& b, uint32_t from, uint32_t n) {
  double num = 0, den = 1e-30;
  for (uint32_t i = from; i < from + n; ++i) {
    num = std::max(num, std::fabs(double(a[i]) - double(b[i])));
    den = std::max(den, std::fabs(double(b[i])));
  }
  return num / den;
}

// Empty-cell skipping against the dense computation: a training step (loss, every parameter's gradient, running
// statistics) and inference (poses, contribution counts) from the same state, over batches of different fill —
// all-empty and all-filled views and a nearly empty batch included — so that each batch has its own row plan and
// recording, with the batch split in parts.
//
// Weights, γ and the fc layers agree with the dense computation to 5e-4 (relative to each group's largest
// gradient). Per-cell biases and β are ill-conditioned: a bias before batch norm gets Σ over rows of gradients
// that nearly cancel, and β's gradient is that sum through the next weights. There the dense computation is the
// less accurate one (it adds the thousands of empty cells' identical terms one by one, 7e-2 off in the nearly empty
// batch, while skipping weights one shared row), so these groups are compared with the double-precision reference
// (net/reference/network_reference.h) instead, with fixed bounds: 5e-5 at realistic fill (4.5e-6 measured, as in
// test_network_reference.cpp) and 1e-3 for the nearly empty batch, where ~1,250 empty cells and ~26 filled ones
// cancel to a remainder far smaller than their terms (3.5e-4 measured).
TEST_F(Network, SkippingEmptyCellsEqualsTheDenseComputation) {
  net::NetworkOptions skip = tiny(5), dense = tiny(5);
  skip.max_part_views = dense.max_part_views = 2;  // parts of 2, 2 and 1 views
  dense.skip_empty_cells = false;
  net::Network a(ctx, skip), b(ctx, dense);
  const std::vector<std::vector<float>> fills = {
      {0.6f, 0.4f, 0.5f, 0.7f, 0.3f}, {0.f, 1.f, 0.2f, 0.9f, 0.5f}, {1.f, 1.f, 1.f, 1.f, 1.f}, {0.f, 0.f, 0.f, 0.f, 0.1f}};
  const double ill_conditioned_bound[] = {5e-5, 5e-5, 5e-5, 1e-3};
  const net::ParameterLayout& L = b.layout();
  std::vector<std::vector<uint32_t>> plans;
  for (size_t i = 0; i < fills.size(); ++i) {
    SCOPED_TRACE("batch " + std::to_string(i));
    Batch batch = random_batch(5, 16, 40 + uint32_t(i), fills[i]);
    const net::NetworkState start = b.download_state();
    for (net::Network* n : {&a, &b}) {
      n->upload_state(start);
      n->upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());
      n->set_step(uint32_t(i) + 1, 1e-3f);
      n->recording(net::Network::Pass::TrainStep).run();
    }
    net::reference::NetworkReferenceSettings rs;
    rs.config = skip.config, rs.batch = skip.batch, rs.seed = skip.seed, rs.step = uint32_t(i) + 1;
    rs.dropout = skip.dropout;
    const std::vector<double> w(start.params.begin(), start.params.end());
    const std::vector<double> truth = net::reference::network_reference(rs, w, batch.cells, batch.t, batch.q).gradients;
    plans.push_back(a.row_plan());
    EXPECT_EQ(b.row_plan(), (std::vector<uint32_t>{512, 512, 256}));
    EXPECT_NEAR(a.download_loss().loss, b.download_loss().loss, 1e-5 * std::fabs(b.download_loss().loss));
    const auto ga = a.download_gradients(), gb = b.download_gradients();
    for (const net::LayerParams& l : L.layers) {
      SCOPED_TRACE(l.shape.name);
      EXPECT_LE(group_difference(ga, gb, l.weight, uint32_t(l.shape.out) * l.ld_in), 5e-4) << "W";
      if (!l.shape.per_cell) {
        EXPECT_LE(group_difference(ga, gb, l.bias, uint32_t(l.shape.out)), 5e-4) << "b";
        continue;
      }
      EXPECT_LE(group_difference(ga, gb, l.gamma, uint32_t(l.shape.out)), 5e-4) << "γ";
      for (auto [name, at] : {std::pair{"b", l.bias}, std::pair{"β", l.beta}})
        EXPECT_LE(group_difference(ga, truth, at, uint32_t(l.shape.out)), ill_conditioned_bound[i]) << name;
    }
    EXPECT_LE(group_difference(ga, gb, L.log_vars, 2), 1e-5) << "s_T, s_q";
    const net::NetworkState sa = a.download_state(), sb = b.download_state();
    EXPECT_LE(max_relative_difference(sa.running_mean, sb.running_mean), 1e-5);
    EXPECT_LE(max_relative_difference(sa.running_var, sb.running_var), 1e-5);

    std::vector<float> ta, qa, tb, qb;
    a.upload_state(sb);
    for (net::Network* n : {&a, &b}) n->recording(net::Network::Pass::InferWithContributions).run();
    a.download_poses(ta, qa);
    b.download_poses(tb, qb);
    EXPECT_LE(max_relative_difference(ta, tb), 1e-5);
    EXPECT_LE(max_relative_difference(qa, qb), 1e-5);
    EXPECT_EQ(a.download_contributions(), b.download_contributions());
  }
  // The plans really differ (fewer rows than cells where cells are empty): each batch took its own recording.
  EXPECT_LT(plans[0][0], 512u);
  EXPECT_LT(plans[3][0], 64u);
  EXPECT_NE(plans[0], plans[1]);
  EXPECT_NE(plans[1], plans[3]);
}

// Inference folds each per-cell batch norm into its GEMM epilogue; the separate batch-norm passes are the reference.
TEST_F(Network, FusedInferenceEqualsSeparateBatchNormPasses) {
  net::NetworkOptions fused = tiny(3), separate = tiny(3);
  separate.fuse_inference_batchnorm = false;
  net::Network a(ctx, fused), b(ctx, separate);
  Batch batch = random_batch(3, 16, 6);
  // Trained a little first, so that the running statistics are not their initial values.
  b.upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());
  for (uint32_t step = 1; step <= 2; ++step) {
    b.set_step(step, 1e-3f);
    b.recording(net::Network::Pass::TrainStep).run();
  }
  a.upload_state(b.download_state());
  std::vector<float> t[2], q[2];
  std::vector<int32_t> counts[2];
  for (int i = 0; i < 2; ++i) {
    net::Network& n = i ? b : a;
    n.upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());
    n.recording(net::Network::Pass::InferWithContributions).run();
    n.download_poses(t[i], q[i]);
    counts[i] = n.download_contributions();
  }
  EXPECT_LE(max_relative_difference(t[0], t[1]), 1e-5);
  EXPECT_LE(max_relative_difference(q[0], q[1]), 1e-5);
  EXPECT_EQ(counts[0], counts[1]);
}

TEST_F(Network, InferenceGivesPosesAndContributionCounts) {
  net::NetworkOptions o = tiny(2);
  net::Network net(ctx, o);
  Batch b = random_batch(o.batch, o.config.grid, 4);
  net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
  rt::RecordingChain& rec = net.recording(net::Network::Pass::InferWithContributions);
  rec.run();
  std::vector<float> t, q;
  net.download_poses(t, q);
  ASSERT_EQ(t.size(), 6u);
  ASSERT_EQ(q.size(), 8u);
  for (float v : t) EXPECT_TRUE(std::isfinite(v));
  // Every max-pool unit has exactly one winner: the counts of a view add up to its units over all levels.
  auto counts = net.download_contributions();
  int64_t units_per_view = 0;
  for (const net::BranchShape& br : net::model_branches(o.config)) units_per_view += (1 << (2 * br.level)) * br.channels;
  for (uint32_t v = 0; v < o.batch; ++v) {
    int64_t sum = 0;
    for (uint32_t c = 0; c < 256; ++c) sum += counts[v * 256 + c];
    EXPECT_EQ(sum, units_per_view) << "view " << v;
  }
  // Inference is deterministic (no dropout, running statistics).
  std::vector<float> t2, q2;
  rec.run();
  net.download_poses(t2, q2);
  EXPECT_EQ(t, t2);
  EXPECT_EQ(q, q2);
}

TEST_F(Network, TinyModelOverfitsAHandfulOfViews) {
  net::NetworkOptions o = tiny(6);
  o.dropout = 0;  // memorising six views is the point here, not regularisation
  net::Network net(ctx, o);
  Batch b = random_batch(o.batch, o.config.grid, 3);
  net.upload_batch(b.cells.data(), b.t.data(), b.q.data());
  rt::RecordingChain& rec = net.recording(net::Network::Pass::TrainStep);
  float first_t = 0, first_q = 0;
  net::LossValues last;
  for (uint32_t step = 1; step <= 200; ++step) {
    net.set_step(step, 3e-3f);
    rec.run();
    last = net.download_loss();
    ASSERT_TRUE(std::isfinite(last.loss)) << "step " << step;
    if (step == 1) first_t = last.t_term, first_q = last.q_term;
  }
  // Both error terms (mean ‖t − t†‖ and ‖q/‖q‖ − q†‖) fall by at least 10×.
  EXPECT_LE(last.t_term, first_t / 10) << first_t << " → " << last.t_term;
  EXPECT_LE(last.q_term, first_q / 10) << first_q << " → " << last.q_term;
}

}  // namespace
}  // namespace sppnet::test
