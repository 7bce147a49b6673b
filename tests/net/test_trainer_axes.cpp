// Every axis must be learnt. The report: on a held-out room (50 training views on an ellipse of 1.5 × 1.0 m),
// 600 steps fitted the long axis but left the short one almost constant (spread 0.08 m against 0.71 m). Here a
// tiny network trains on views whose keypoints depend on the pose (a room's walls seen from such an ellipse, 10 m
// from the origin) and must predict each horizontal coordinate of its training views with a spread and a
// correlation close to the truth's, and the constant height as constant.
//
// What the investigation found (lavapipe, width 1/16, 24 views, batch 8): in world coordinates 90 steps leave the
// mean 0.3 m off and correlations at 0.94; in the normalised frame the mean is right from the start and both axes
// reach 0.98. With the paper's dropout of 0.5 a network this small does not learn the short axis in such a budget
// at all (spread 0.03 m; at batch 20 a translation output constant over all views, as if every ReLU of the 40-D
// translation head were inactive — not checked unit by unit),
// whichever the frame — so this test trains without dropout; a constant axis is a matter of training noise and
// length, not of an index. 90 steps left a 0.3 m error in the constant height for some seeds (2 of 8 with s_T = 0,
// 4 of 8 with the frame's s_T = −ln scale); 150 steps pass all 8 with the frame's s_T (6 of 8 with s_T = 0).
#include <gtest/gtest.h>

#include <cmath>

#include "net/checkpoint.h"
#include "net/predictor.h"
#include "net/trainer.h"
#include "tests/support/room_views.h"
#include "tests/support/vulkan_test.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

struct AxisFit {
  double correlation = 0, spread_predicted = 0, spread_true = 0;
};

AxisFit fit_of(const std::vector<double>& predicted, const std::vector<double>& truth) {
  const double n = double(predicted.size());
  double mp = 0, mt = 0;
  for (size_t i = 0; i < predicted.size(); ++i) mp += predicted[i] / n, mt += truth[i] / n;
  double spt = 0, spp = 0, stt = 0;
  for (size_t i = 0; i < predicted.size(); ++i) {
    spt += (predicted[i] - mp) * (truth[i] - mt);
    spp += (predicted[i] - mp) * (predicted[i] - mp);
    stt += (truth[i] - mt) * (truth[i] - mt);
  }
  AxisFit f;
  f.correlation = spp > 0 && stt > 0 ? spt / std::sqrt(spp * stt) : 0;
  f.spread_predicted = std::sqrt(spp / n);
  f.spread_true = std::sqrt(stt / n);
  return f;
}

using TrainerAxes = VulkanTest;

TEST_F(TrainerAxes, EveryAxisOfAnEllipticPathIsLearnt) {
  TempDir dir;
  const std::vector<synth::View> views = room_views(24, 5);  // semi-axes 1.5 m and 1.0 m around (10, −4, 1.5)
  const net::InMemoryViews source(views);
  net::TrainOptions o;
  o.config.grid = 16;
  o.config.parameter_multiplier = 1.0 / 16;
  o.batch = 8;
  o.epochs = 0;
  o.max_steps = 150;
  o.dropout = 0;
  o.seed = 3;
  o.checkpoint = dir.file("model.sppc");
  o.checkpoint_seconds = 1e9;
  net::Trainer(ctx, o, source).run();

  net::Predictor predictor(ctx, net::read_checkpoint(o.checkpoint), {8, 0, false});
  std::vector<const synth::View*> ptrs;
  for (const synth::View& v : views) ptrs.push_back(&v);
  const std::vector<net::Prediction> predicted = predictor.predict(ptrs);
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<double> p, t;
    for (size_t i = 0; i < views.size(); ++i) p.push_back(predicted[i].pose.c[axis]), t.push_back(views[i].pose.c[axis]);
    const AxisFit f = fit_of(p, t);
    EXPECT_GE(f.correlation, 0.95) << "axis " << axis;
    EXPECT_GE(f.spread_predicted, 0.6 * f.spread_true) << "axis " << axis;
    EXPECT_LE(f.spread_predicted, 1.4 * f.spread_true) << "axis " << axis;
  }
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_NEAR(predicted[i].pose.c.z(), views[i].pose.c.z(), 0.25) << views[i].name;
  }
}

}  // namespace
}  // namespace sppnet::test
