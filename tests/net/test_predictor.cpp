// net/predictor.h: predictions do not depend on the batch size, agree with the network run by hand, and every
// max-pool unit is credited to exactly one keypoint or to the empty cells.
#include <gtest/gtest.h>

#include <cmath>

#include "net/checkpoint.h"
#include "net/grid_encoder.h"
#include "net/pose_frame.h"
#include "net/predictor.h"
#include "tests/support/random_views.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using Predictor = VulkanTest;

net::ModelConfig tiny_config() {
  net::ModelConfig c;
  c.grid = 16;
  c.parameter_multiplier = 1.0 / 16;
  return c;
}

// A model after a few training steps, so that the running statistics are not their initial values.
net::NetworkState trained_state(rt::Context& ctx, const std::vector<synth::View>& views) {
  net::NetworkOptions o;
  o.config = tiny_config();
  o.batch = uint32_t(views.size());
  net::Network net(ctx, o);
  std::vector<const synth::View*> ptrs;
  std::vector<uint64_t> seeds;
  std::vector<float> t, q;
  for (const synth::View& v : views) {
    ptrs.push_back(&v);
    seeds.push_back(seeds.size());
    t.insert(t.end(), {float(v.pose.c.x()), float(v.pose.c.y()), float(v.pose.c.z())});
    q.insert(q.end(), {float(v.pose.q.w()), float(v.pose.q.x()), float(v.pose.q.y()), float(v.pose.q.z())});
  }
  std::vector<float> cells(views.size() * 256 * net::Network::kInputStride);
  net::encode_batch(std::span<const synth::View* const>(ptrs), 16, seeds, cells.data(), nullptr);
  net.upload_batch(cells.data(), t.data(), q.data());
  for (uint32_t step = 1; step <= 3; ++step) {
    net.set_step(step, 1e-3f);
    net.recording(net::Network::Pass::TrainStep).run();
  }
  return net.download_state();
}

std::vector<const synth::View*> pointers(const std::vector<synth::View>& views) {
  std::vector<const synth::View*> p;
  for (const synth::View& v : views) p.push_back(&v);
  return p;
}

TEST_F(Predictor, BatchSizeDoesNotChangePredictions) {
  auto views = random_views(5, 7, 120);
  const net::NetworkState state = trained_state(ctx, views);
  net::Predictor one(ctx, tiny_config(), state), three(ctx, tiny_config(), state, {3, 0, true});
  auto ptrs = pointers(views);
  const auto a = one.predict(ptrs), b = three.predict(ptrs);  // three: a full batch, then 2 views + 1 padding
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_LE((a[i].pose.c - b[i].pose.c).norm(), 1e-5 * (1 + a[i].pose.c.norm())) << i;
    EXPECT_LE(std::fabs(std::fabs(a[i].pose.q.dot(b[i].pose.q)) - 1), 1e-5) << i;
    EXPECT_EQ(a[i].keypoint_units, b[i].keypoint_units) << i;
    EXPECT_EQ(a[i].filled_cells, b[i].filled_cells) << i;
  }
  // A single view gives what it gives inside a call of several.
  const net::Prediction alone = one.predict(views[3]);
  EXPECT_EQ(alone.keypoint_units, a[3].keypoint_units);
  EXPECT_EQ(alone.pose.c, a[3].pose.c);
}

TEST_F(Predictor, MatchesTheNetworkRunByHand) {
  auto views = random_views(2, 8, 150);
  const net::NetworkState state = trained_state(ctx, views);
  net::Predictor predictor(ctx, tiny_config(), state);
  const net::Prediction p = predictor.predict(views[1]);

  net::NetworkOptions o;
  o.config = tiny_config();
  o.batch = 1;
  o.skip_empty_cells = false;  // the dense computation, independently of the predictor's path
  net::Network net(ctx, o);
  net.upload_state(state);
  const net::GridEncoding e = net::encode_grid(views[1].keypoints, 640, 480, 16, net::prediction_seed(0, views[1].name));
  const float zeros[4] = {0, 0, 0, 0};
  net.upload_batch(e.cells.data(), zeros, zeros);
  net.recording(net::Network::Pass::Infer).run();
  std::vector<float> t, q;
  net.download_poses(t, q);
  EXPECT_NEAR(p.pose.c.x(), t[0], 1e-5 * (1 + std::fabs(t[0])));
  EXPECT_NEAR(p.pose.c.y(), t[1], 1e-5 * (1 + std::fabs(t[1])));
  EXPECT_NEAR(p.pose.c.z(), t[2], 1e-5 * (1 + std::fabs(t[2])));
  Eigen::Quaterniond want(q[0], q[1], q[2], q[3]);
  EXPECT_NEAR(std::fabs(p.pose.q.dot(want.normalized())), 1.0, 1e-5);
  EXPECT_GE(p.pose.q.w(), 0.0);
  EXPECT_NEAR(p.pose.q.norm(), 1.0, 1e-12);
  EXPECT_EQ(p.filled_cells, e.filled);
}

TEST_F(Predictor, EveryUnitIsCreditedToOneKeypointOrToTheEmptyCells) {
  auto views = random_views(3, 9, 90);
  views[2].keypoints.clear();  // a view without features: all units go to the empty cells
  const net::NetworkState state = trained_state(ctx, views);
  net::Predictor predictor(ctx, tiny_config(), state, {2, 4, true});
  const auto preds = predictor.predict(pointers(views));
  for (size_t i = 0; i < views.size(); ++i) {
    SCOPED_TRACE("view " + std::to_string(i));
    const net::Prediction& p = preds[i];
    ASSERT_EQ(p.keypoint_units.size(), views[i].keypoints.size());
    int64_t sum = p.empty_cell_units;
    for (int32_t u : p.keypoint_units) sum += u;
    EXPECT_EQ(sum, predictor.units_per_view());
    EXPECT_TRUE(p.pose.c.allFinite());
    // Only the keypoint each cell kept can win units.
    const net::GridEncoding e = net::encode_grid(views[i].keypoints, 640, 480, 16, net::prediction_seed(4, views[i].name));
    std::vector<bool> kept(views[i].keypoints.size(), false);
    for (int32_t k : e.keypoint)
      if (k >= 0) kept[size_t(k)] = true;
    for (size_t k = 0; k < kept.size(); ++k)
      if (!kept[k]) {
        EXPECT_EQ(p.keypoint_units[k], 0) << k;
      }
    EXPECT_EQ(p.filled_cells, e.filled);
  }
  EXPECT_EQ(preds[2].filled_cells, 0u);
  EXPECT_EQ(preds[2].empty_cell_units, predictor.units_per_view());
  EXPECT_LT(preds[0].empty_cell_units, predictor.units_per_view());
}

TEST_F(Predictor, ACheckpointsRegressionFrameIsUndone) {
  // A model trained in a normalised frame predicts world coordinates: centre + scale · output, in double on the
  // host when built from the checkpoint, or from the frame folded into the translation layer (what apps do).
  auto views = random_views(3, 12, 80);
  net::Checkpoint model;
  model.config = tiny_config();
  model.state = trained_state(ctx, views);
  model.frame.centre = Eigen::Vector3d(1000.25, -250.5, 12.0);
  model.frame.scale = 3.5;
  net::Predictor raw(ctx, model.config, model.state), framed(ctx, model);
  net::NetworkState folded_state = model.state;
  net::fold_pose_frame(model.config, folded_state.params, model.frame);
  net::Predictor folded(ctx, model.config, folded_state);
  for (const synth::View& v : views) {
    const net::Prediction r = raw.predict(v), f = framed.predict(v), g = folded.predict(v);
    EXPECT_EQ(f.pose.c, model.frame.to_world(r.pose.c)) << v.name;
    EXPECT_EQ(f.pose.q.coeffs(), r.pose.q.coeffs()) << v.name;
    // Folded: float32 outputs of about 1000 round at ~1e-4.
    EXPECT_LE((g.pose.c - f.pose.c).norm(), 5e-4) << v.name;
    EXPECT_EQ(g.pose.q.coeffs(), r.pose.q.coeffs()) << v.name;
  }
}

// K encodings: the first is the K = 1 prediction's (same seed), encoding k that of seed + k; the pose is the
// centres' mean and the sign-aligned, normalised quaternion mean. Contributions and filled cells are the first's.
TEST_F(Predictor, SeveralEncodingsAverageThePosesOfConsecutiveSeeds) {
  auto views = random_views(4, 13, 150);  // 150 keypoints on 256 cells: collisions, so the seeds choose
  net::Checkpoint model;
  model.config = tiny_config();
  model.state = trained_state(ctx, views);
  model.frame.centre = Eigen::Vector3d(3, -2, 1);
  model.frame.scale = 2;
  const uint64_t seed = 40;
  const uint32_t K = 3;
  net::Predictor averaged(ctx, model, {3, seed, true, K});
  const auto ptrs = pointers(views);
  const auto got = averaged.predict(ptrs);  // a full batch, then one view and two of padding
  std::vector<std::vector<net::Prediction>> single;
  for (uint32_t k = 0; k < K; ++k) single.push_back(net::Predictor(ctx, model, {1, seed + k, true}).predict(ptrs));
  ASSERT_EQ(got.size(), views.size());
  int differing = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (uint32_t k = 0; k < K; ++k) {
      const net::Prediction& p = single[k][i];
      c += p.pose.c / K;
      Eigen::Vector4d qk(p.pose.q.w(), p.pose.q.x(), p.pose.q.y(), p.pose.q.z());
      if (k > 0 && qk.dot(q) < 0) qk = -qk;
      q += qk;
    }
    q.normalize();
    if (q[0] < 0) q = -q;
    EXPECT_LE((got[i].pose.c - c).norm(), 1e-5 * (1 + c.norm())) << views[i].name;
    EXPECT_LE(std::fabs(std::fabs(got[i].pose.q.dot(Eigen::Quaterniond(q[0], q[1], q[2], q[3]))) - 1), 1e-6)
        << views[i].name;
    EXPECT_EQ(got[i].keypoint_units, single[0][i].keypoint_units) << views[i].name;
    EXPECT_EQ(got[i].filled_cells, single[0][i].filled_cells) << views[i].name;
    differing += (single[1][i].pose.c - single[0][i].pose.c).norm() > 1e-6;
  }
  EXPECT_GT(differing, 0) << "the seeds drew the same keypoints for every view: nothing was averaged";
  EXPECT_THROW(net::Predictor(ctx, model, {1, seed, false, 0}), std::invalid_argument);
}

TEST_F(Predictor, RefusesTheStateOfAnotherModel) {
  auto views = random_views(2, 10, 50);
  const net::NetworkState state = trained_state(ctx, views);
  net::ModelConfig wider = tiny_config();
  wider.parameter_multiplier = 0.25;
  EXPECT_THROW(net::Predictor(ctx, wider, state), std::invalid_argument);
  EXPECT_THROW(net::Predictor(ctx, tiny_config(), state, {0, 0, true}), std::invalid_argument);
}

TEST_F(Predictor, AViewWithoutImageSizeIsNamed) {
  auto views = random_views(2, 11, 20);
  const net::NetworkState state = trained_state(ctx, views);
  net::Predictor predictor(ctx, tiny_config(), state);
  views[1].intrinsics.width = 0;
  try {
    predictor.predict(views[1]);
    FAIL() << "a view without image size was predicted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'view1'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sppnet::test
