// The trainer on a dozen synthetic views (random keypoints in a 640×480 image, random poses): the position term
// falls, a seed repeats its losses exactly, budgets of steps and time end where they say, the learning-rate
// schedules and the targets' frame are as asked, bad options are refused, and a view that cannot be built stops
// the run when its batch (prepared beside the step before) is due. Resuming and checkpoints:
// test_trainer_checkpoints.cpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "net/trainer.h"
#include "tests/support/room_views.h"
#include "tests/net/trainer_test_support.h"

namespace sppnet::test {
namespace {

TEST_F(Trainer, PositionTermFallsOverEpochs) {
  // The total loss alone proves nothing: s_q lowers it with nothing learnt. The position term must fall well
  // below what predicting the cameras' centre scores, so the views must tell poses apart: a room's walls seen
  // from an ellipse (random keypoints, as above, can only be memorised). No dropout: a network this small (fc
  // layers of 128) learns too noisily with it for 30 epochs to show anything.
  const std::vector<synth::View> room = room_views(12, 4);
  const net::InMemoryViews room_source(room);
  net::TrainOptions o = tiny(30);
  o.dropout = 0;
  o.log_csv = dir.file("train.csv");
  o.log_epochs = 1;
  const net::PoseFrame frame = net::fit_pose_frame(room_source);
  double centre_error = 0;  // the position term of predicting the centre for every view
  for (const synth::View& v : room) centre_error += frame.to_frame(v.pose.c).norm() / double(room.size());
  net::Trainer trainer(ctx, o, room_source);
  EXPECT_EQ(trainer.batches_per_epoch(), 3u);
  int told = 0;
  const net::TrainResult r = trainer.run({.on_log = [&](const net::TrainLog&) { ++told; }});
  ASSERT_EQ(r.logs.size(), 30u);
  EXPECT_EQ(told, 30);
  EXPECT_EQ(r.last_step, 90u);
  EXPECT_EQ(r.reason, net::StopReason::Epochs);
  const double last = (r.logs[27].t_term + r.logs[28].t_term + r.logs[29].t_term) / 3;  // epochs are noisy
  EXPECT_LT(last, 0.75 * centre_error) << "position term " << r.logs.front().t_term << " → " << last
                                       << "; the centre scores " << centre_error;
  EXPECT_LT(r.logs.back().loss, r.logs.front().loss);
  // The CSV: a header and one line per epoch, the last at step 90.
  const auto csv = lines_of(o.log_csv);
  ASSERT_EQ(csv.size(), 31u);
  EXPECT_EQ(csv[0], net::kTrainLogHeader);
  EXPECT_EQ(csv.back().rfind("90,30,", 0), 0u) << csv.back();
}

TEST_F(Trainer, SameSeedGivesIdenticalLosses) {
  const net::TrainOptions o = tiny(2);
  const auto a = net::Trainer(ctx, o, source).run();
  const auto b = net::Trainer(ctx, o, source).run();
  expect_same_logs(a.logs, b.logs);
  net::TrainOptions other = o;
  other.seed = 22;
  const auto c = net::Trainer(ctx, other, source).run();
  EXPECT_NE(c.logs[0].loss, a.logs[0].loss);
}

// A source that builds every view into the caller's scratch (as synthetic views are rebuilt from their records),
// counting the views it built; safe on several threads as each call has its own scratch.
class RebuiltViews final : public net::ViewSource {
 public:
  explicit RebuiltViews(const std::vector<synth::View>& v) : views_(v) {}
  std::size_t size() const override { return views_.size(); }
  synth::Pose pose(std::size_t i) const override { return views_[i].pose; }
  const synth::View& view(std::size_t i, synth::View& scratch) const override {
    scratch = views_[i];
    ++built;
    return scratch;
  }
  mutable std::atomic<int> built{0};

 private:
  const std::vector<synth::View>& views_;
};

// A source whose geometry-only views carry poisoned descriptors (all 255), made right only where the trainer asks:
// training must read no descriptor it did not ask for. It counts the keypoints completed.
class LazyDescriptorViews final : public net::ViewSource {
 public:
  explicit LazyDescriptorViews(const std::vector<synth::View>& v) : views_(v) {}
  std::size_t size() const override { return views_.size(); }
  synth::Pose pose(std::size_t i) const override { return views_[i].pose; }
  const synth::View& view(std::size_t i, synth::View& scratch) const override { return scratch = views_[i]; }
  const synth::View& view_geometry(std::size_t i, synth::View& scratch) const override {
    scratch = views_[i];
    for (synth::Keypoint& k : scratch.keypoints) k.descriptor.fill(255);
    return scratch;
  }
  void complete_descriptors(std::size_t i, synth::View& scratch, std::span<const int32_t> keypoints) const override {
    for (const int32_t k : keypoints) {
      if (k < 0) continue;
      scratch.keypoints[size_t(k)].descriptor = views_[i].keypoints[size_t(k)].descriptor;
      ++completed;
    }
  }
  mutable std::atomic<int> completed{0};

 private:
  const std::vector<synth::View>& views_;
};

TEST_F(Trainer, DescriptorsAreReadOnlyForTheKeypointsTheEncoderKeeps) {
  const net::TrainOptions o = tiny(2);
  StepLosses in_memory, lazy;
  net::Trainer(ctx, o, source).run(in_memory.callbacks());
  LazyDescriptorViews lazy_source(views);
  net::Trainer(ctx, o, lazy_source).run(lazy.callbacks());
  expect_same_steps(lazy.steps, in_memory.steps);
  size_t keypoints = 0;
  for (const synth::View& v : views) keypoints += v.keypoints.size();
  EXPECT_GT(lazy_source.completed.load(), 0);
  EXPECT_LE(lazy_source.completed.load(), 2 * 256 * int(views.size())) << "at most one keypoint per cell and view";
  EXPECT_LT(lazy_source.completed.load(), 2 * int(keypoints)) << "fewer than every keypoint of every view";
}

TEST_F(Trainer, ARebuildingOrConcatenatedSourceTrainsAsViewsInMemory) {
  const net::TrainOptions o = tiny(2);
  StepLosses in_memory, rebuilt, joined;
  net::Trainer(ctx, o, source).run(in_memory.callbacks());
  RebuiltViews rebuilding(views);
  net::Trainer(ctx, o, rebuilding).run(rebuilt.callbacks());
  EXPECT_EQ(rebuilding.built.load(), 24);  // 2 epochs of 3 batches of 4
  expect_same_steps(rebuilt.steps, in_memory.steps);
  // Real views first, then the rest: the same twelve views in the same order.
  const std::vector<synth::View> first(views.begin(), views.begin() + 5), rest(views.begin() + 5, views.end());
  const net::InMemoryViews a(first);
  const RebuiltViews b(rest);
  const net::ConcatenatedViews both(a, b);
  net::Trainer(ctx, o, both).run(joined.callbacks());
  expect_same_steps(joined.steps, in_memory.steps);
}

// A source whose views past the first `good` builds cannot be made (as a damaged store's record would fail).
class FailingViews final : public net::ViewSource {
 public:
  FailingViews(const std::vector<synth::View>& v, int good) : views_(v), good_(good) {}
  std::size_t size() const override { return views_.size(); }
  synth::Pose pose(std::size_t i) const override { return views_[i].pose; }
  const synth::View& view(std::size_t i, synth::View& scratch) const override {
    if (built++ >= good_) throw std::runtime_error("view " + std::to_string(i) + " cannot be built");
    return scratch = views_[i];
  }
  mutable std::atomic<int> built{0};

 private:
  const std::vector<synth::View>& views_;
  int good_;
};

// Batch k + 1 is prepared on a worker thread while the device runs batch k: what preparing it throws reaches the
// caller when the batch is due, and a batch the budget leaves unused neither throws nor is waited for.
TEST_F(Trainer, AViewThatCannotBeBuiltStopsTheRunWhenItsBatchIsDue) {
  net::TrainOptions o = tiny(2);
  o.checkpoint.clear();
  {
    const FailingViews broken(views, 8);  // the third batch (steps of 4 views) fails
    StepLosses seen;
    try {
      net::Trainer(ctx, o, broken).run(seen.callbacks());
      ADD_FAILURE() << "a view that cannot be built must stop the run";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cannot be built"), std::string::npos) << e.what();
    }
    EXPECT_EQ(seen.steps.size(), 2u) << "the steps before the failing batch ran";
  }
  {
    const FailingViews broken(views, 4);  // the second batch fails, but a time budget ends the run after the first
    o.max_seconds = 1e-9;
    const auto r = net::Trainer(ctx, o, broken).run();
    EXPECT_EQ(r.last_step, 1u);
    EXPECT_EQ(r.reason, net::StopReason::Time);
    EXPECT_GE(r.prepare_seconds, 0.0);
  }
  {
    const FailingViews broken(views, 8);
    o.max_seconds = 0;
    o.max_steps = 2;  // the third batch is never prepared
    const auto r = net::Trainer(ctx, o, broken).run();
    EXPECT_EQ(r.last_step, 2u);
    EXPECT_EQ(broken.built.load(), 8);
  }
}

TEST_F(Trainer, ATimeBudgetEndsTheRun) {
  net::TrainOptions o = tiny(1000);
  o.max_seconds = 1e-9;  // over after the first step
  const auto r = net::Trainer(ctx, o, source).run();
  EXPECT_EQ(r.reason, net::StopReason::Time);
  EXPECT_EQ(r.last_step, 1u);
  ASSERT_EQ(r.logs.size(), 1u);  // the run's end is always logged
  EXPECT_EQ(r.logs[0].steps, 1u);
}

TEST_F(Trainer, TheLearningRateWarmsUpLinearlyThenDropsByEpochs) {
  net::TrainOptions o = tiny(1);
  o.lr = 2e-3f;
  o.lr_step_epochs = 3;
  o.lr_factor = 0.5f;
  EXPECT_FLOAT_EQ(net::lr_of(o, 0, 1), 2e-3f);  // no warm-up: the full rate from the first step
  o.warmup_steps = 4;
  EXPECT_FLOAT_EQ(net::lr_of(o, 0, 1), 0.5e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 0, 3), 1.5e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 0, 4), 2e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 2, 40), 2e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 3, 41), 1e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 6, 80), 0.5e-3f);
}

TEST_F(Trainer, ALearningRateScheduleInStepsIgnoresEpochs) {
  net::TrainOptions o = tiny(1);
  o.lr = 2e-3f;
  o.lr_step_epochs = 1;  // would drop every epoch; the step count takes precedence
  o.lr_step_steps = 400;
  o.lr_factor = 0.1f;
  EXPECT_FLOAT_EQ(net::lr_of(o, 0, 1), 2e-3f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 7, 400), 2e-3f);  // steps 1 … 400 at the full rate, whatever the epoch
  EXPECT_FLOAT_EQ(net::lr_of(o, 7, 401), 2e-4f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 9, 800), 2e-4f);
  EXPECT_FLOAT_EQ(net::lr_of(o, 9, 801), 2e-5f);
}

TEST_F(Trainer, TheFrameKeepsThePapersBalanceOfPositionAndRotation) {
  // In a frame of scale s every position error is s times smaller, so s_T starts at −ln s: e^(−s_T) · error in the
  // frame is then the paper's e^0 · error in world units, and s_q keeps its −3.
  std::vector<synth::View> wide = views;
  for (synth::View& v : wide) v.pose.c *= 40.0;
  const net::InMemoryViews wide_source(wide);
  net::TrainOptions o = tiny(1);
  net::Trainer trainer(ctx, o, wide_source);
  const std::vector<float> w = trainer.network().download_parameters();
  const uint32_t s = trainer.network().layout().log_vars;
  EXPECT_GT(trainer.frame().scale, 10.0);
  EXPECT_NEAR(w[s], -std::log(trainer.frame().scale), 1e-6);
  EXPECT_EQ(w[s + 1], -3.f);
  o.raw_targets = true;
  net::Trainer raw(ctx, o, wide_source);
  EXPECT_EQ(raw.network().download_parameters()[s], 0.f);
}

TEST_F(Trainer, APositionWeightLowersTheStartOfTheLearnedPositionLogVariance) {
  // Weight W on the position term: e^(−s_T) grows by W, so s_T starts ln W below the paper's, in either frame;
  // s_q is the paper's.
  std::vector<synth::View> wide = views;
  for (synth::View& v : wide) v.pose.c *= 40.0;
  const net::InMemoryViews wide_source(wide);
  net::TrainOptions o = tiny(1);
  o.position_weight = 4.f;
  net::Trainer trainer(ctx, o, wide_source);
  const std::vector<float> w = trainer.network().download_parameters();
  const uint32_t s = trainer.network().layout().log_vars;
  EXPECT_NEAR(w[s], -std::log(trainer.frame().scale) - std::log(4.0), 1e-5);
  EXPECT_EQ(w[s + 1], -3.f);
  o.raw_targets = true;
  net::Trainer raw(ctx, o, wide_source);
  EXPECT_NEAR(raw.network().download_parameters()[s], -std::log(4.0), 1e-6);
  for (const float bad : {0.f, -1.f, 1e4f, std::nanf("")}) {
    o.position_weight = bad;
    EXPECT_THROW(net::Trainer(ctx, o, wide_source), std::invalid_argument) << bad;
  }
}

TEST_F(Trainer, NormalisedTargetsUseTheCamerasFrame) {
  // Far from the origin the frame moves the targets to the cameras' centre and spread.
  std::vector<synth::View> far = views;
  for (synth::View& v : far) v.pose.c = 50.0 * v.pose.c + Eigen::Vector3d(1000, -2000, 30);
  const net::InMemoryViews far_source(far);
  const net::PoseFrame f = net::fit_pose_frame(far_source);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const synth::View& v : far) mean += v.pose.c / double(far.size());
  EXPECT_LT((f.centre - mean).norm(), 1e-9);
  double rms = 0;
  for (const synth::View& v : far) rms += f.to_frame(v.pose.c).squaredNorm() / double(far.size());
  EXPECT_NEAR(rms, 1.0, 1e-12);
  net::TrainOptions o = tiny(1);
  net::Trainer trainer(ctx, o, far_source);
  EXPECT_EQ(trainer.frame(), f);
  // The first step's position term is of order one regressed unit, not of the 2 km offset.
  const auto r = trainer.run();
  EXPECT_LT(r.logs[0].t_term, 5.0);
  o.raw_targets = true;
  net::Trainer raw(ctx, o, far_source);
  EXPECT_TRUE(raw.frame().is_identity());
  EXPECT_GT(raw.run().logs[0].t_term, 1000.0);
}

TEST_F(Trainer, NonFiniteOrAbsurdOptionsAreRefused) {
  auto refused = [&](auto edit) {
    net::TrainOptions o = tiny(1);
    edit(o);
    EXPECT_THROW(net::Trainer(ctx, o, source), std::invalid_argument);
  };
  refused([](net::TrainOptions& o) { o.lr = std::numeric_limits<float>::quiet_NaN(); });
  refused([](net::TrainOptions& o) { o.lr = 1e30f; });
  refused([](net::TrainOptions& o) { o.lr = 0; });
  refused([](net::TrainOptions& o) { o.lr_factor = std::numeric_limits<float>::infinity(); });
  refused([](net::TrainOptions& o) { o.dropout = 1; });
  refused([](net::TrainOptions& o) { o.weight_decay = -1; });
  refused([](net::TrainOptions& o) { o.max_seconds = std::numeric_limits<double>::quiet_NaN(); });
  refused([](net::TrainOptions& o) { o.epochs = 0; });  // no budget at all
  refused([](net::TrainOptions& o) { o.batch = 13; });  // more than the 12 views
}

}  // namespace
}  // namespace sppnet::test
