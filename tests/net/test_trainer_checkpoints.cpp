// The trainer's checkpoints and resumes, on the dozen random views of trainer_test_support.h: a resumed run
// continues exactly as an uninterrupted one (also from mid-epoch), checkpoints are written only as often as asked
// and the log never runs ahead of them, a resume with other settings is refused unless asked, and a NaN loss or
// NaN parameters stop training without touching the last good checkpoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "net/checkpoint.h"
#include "net/trainer.h"
#include "tests/net/trainer_test_support.h"

namespace sppnet::test {
namespace {

TEST_F(Trainer, ResumingContinuesExactlyAsAnUninterruptedRun) {
  StepLosses whole;
  const auto whole_run = net::Trainer(ctx, tiny(4), source).run(whole.callbacks());

  // Stop mid-epoch on a step budget (5 of 12 steps), then resume to the end.
  net::TrainOptions first = tiny(4);
  first.max_steps = 5;
  first.checkpoint = dir.file("model.sppc");
  first.log_csv = dir.file("train.csv");
  StepLosses joined;
  const auto head = net::Trainer(ctx, first, source).run(joined.callbacks());
  EXPECT_EQ(head.reason, net::StopReason::Steps);
  EXPECT_EQ(head.last_step, 5u);
  EXPECT_EQ(net::read_checkpoint(first.checkpoint).step, 5u);
  EXPECT_EQ(net::read_checkpoint(first.checkpoint).epoch, 1u);
  net::TrainOptions rest = tiny(4);
  rest.checkpoint = first.checkpoint;
  rest.log_csv = first.log_csv;
  rest.resume = true;
  rest.seed = 999;  // ignored: a resumed run continues its checkpoint's streams
  net::Trainer resumed(ctx, rest, source);
  EXPECT_EQ(resumed.start_step(), 5u);
  EXPECT_EQ(resumed.start_epoch(), 1u);
  const auto tail = resumed.run(joined.callbacks());
  EXPECT_EQ(tail.first_step, 5u);
  EXPECT_EQ(tail.last_step, 12u);
  expect_same_steps(joined.steps, whole.steps);
  EXPECT_EQ(net::read_checkpoint(first.checkpoint).epoch, 4u);
  // The log: tiny epochs (3 steps) are logged 4 at a time (12 steps). The run that stopped at 5 logged its part,
  // and its checkpoint carried that part's sums: the resumed run replaces the part by the uninterrupted run's row.
  const auto csv = lines_of(first.log_csv);
  ASSERT_EQ(csv.size(), 2u);
  EXPECT_EQ(csv[1].rfind("12,4,", 0), 0u) << csv[1];
  ASSERT_EQ(whole_run.logs.size(), 1u);
  EXPECT_EQ(whole_run.logs[0].step, 12u);
  ASSERT_EQ(tail.logs.size(), 1u);
  EXPECT_EQ(tail.logs[0].steps, 12u);
  EXPECT_EQ(tail.logs[0].loss, whole_run.logs[0].loss);
  EXPECT_EQ(tail.logs[0].q_term, whole_run.logs[0].q_term);
  // Nothing is left to do once the budget is reached.
  const auto again = net::Trainer(ctx, rest, source).run();
  EXPECT_EQ(again.reason, net::StopReason::AlreadyDone);
  EXPECT_TRUE(again.logs.empty());
}

TEST_F(Trainer, CheckpointsAtMostAsOftenAsAskedAndTheLogFollowsThem) {
  net::TrainOptions o = tiny(3);
  o.checkpoint = dir.file("model.sppc");
  o.log_csv = dir.file("train.csv");
  o.log_epochs = 1;
  o.checkpoint_seconds = 1e6;  // never within the run: only the final one
  std::vector<uint32_t> saved;
  std::vector<size_t> log_lines_when_saved;
  const auto r = net::Trainer(ctx, o, source).run({.on_saved = [&](uint32_t step) {
    saved.push_back(step);
    log_lines_when_saved.push_back(lines_of(o.log_csv).size());
  }});
  EXPECT_EQ(r.checkpoints, 1u);
  EXPECT_EQ(saved, std::vector<uint32_t>{9});
  EXPECT_EQ(log_lines_when_saved, std::vector<size_t>{4});  // header + 3 epochs, written after the checkpoint

  // A resumed run truncates the log to its checkpoint: here a checkpoint of step 3 (one epoch), inside the first
  // row's window, whose sums it carries; the resumed run's row at step 6 covers epochs 1 and 2.
  net::TrainOptions short_run = tiny(1);
  short_run.checkpoint = dir.file("short.sppc");
  net::Trainer(ctx, short_run, source).run();
  net::TrainOptions more = o;
  more.checkpoint = short_run.checkpoint;
  more.resume = true;
  more.epochs = 2;
  net::Trainer(ctx, more, source).run();
  const auto csv = lines_of(o.log_csv);
  ASSERT_EQ(csv.size(), 2u);  // header, epochs 1 and 2 in one row, as an uninterrupted run of 2 epochs writes it
  EXPECT_EQ(csv[1].rfind("6,2,", 0), 0u) << csv[1];
}

TEST_F(Trainer, ResumingWithAnotherConfigurationOrSettingsIsRefused) {
  net::TrainOptions o = tiny(1);
  o.checkpoint = dir.file("model.sppc");
  net::Trainer(ctx, o, source).run();
  o.epochs = 2;
  o.resume = true;
  net::TrainOptions other = o;
  other.config.pooling = net::Pooling::Single;
  EXPECT_THROW(net::Trainer(ctx, other, source), net::CheckpointError);

  other = o;
  other.lr = 1e-4f;
  other.dropout = 0.25f;
  try {
    net::Trainer(ctx, other, source);
    FAIL() << "a changed learning rate was accepted";
  } catch (const net::CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("lr 0.003 (now 0.0001)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dropout 0.5 (now 0.25)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--override"), std::string::npos) << msg;
  }
  other.allow_changes = true;
  EXPECT_NO_THROW(net::Trainer(ctx, other, source));
  // The targets cannot change, asked or not: the outputs would mean other coordinates.
  other.raw_targets = true;
  EXPECT_THROW(net::Trainer(ctx, other, source), net::CheckpointError);
  // Nor can the views (their number is recorded) without asking.
  const std::vector<synth::View> fewer(views.begin(), views.end() - 4);
  const net::InMemoryViews fewer_source(fewer);
  EXPECT_THROW(net::Trainer(ctx, o, fewer_source), net::CheckpointError);
}

TEST_F(Trainer, NanLossStopsAndKeepsTheLastGoodCheckpoint) {
  net::TrainOptions o = tiny(1);
  o.checkpoint = dir.file("model.sppc");
  o.log_csv = dir.file("train.csv");
  net::Trainer(ctx, o, source).run();
  const auto good = bytes_of(o.checkpoint);
  const auto good_log = lines_of(o.log_csv);

  std::vector<synth::View> poisoned = views;
  poisoned[5].pose.c.x() = std::numeric_limits<double>::quiet_NaN();
  const net::InMemoryViews poisoned_source(poisoned);
  o.epochs = 3;
  o.resume = true;
  o.checkpoint_seconds = 1e6;
  net::Trainer trainer(ctx, o, poisoned_source);
  try {
    trainer.run();
    FAIL() << "a NaN target trained without complaint";
  } catch (const net::DivergedError& e) {
    EXPECT_EQ(e.epoch, 2u);
    EXPECT_GE(e.step, 4u);
    EXPECT_LE(e.step, 6u);
    EXPECT_NE(std::string(e.what()).find("epoch 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes_of(o.checkpoint), good);
  EXPECT_EQ(lines_of(o.log_csv), good_log);
}

TEST_F(Trainer, NonFiniteParametersAreNeverCheckpointed) {
  // A NaN in Adam's second moment turns the next update into NaN parameters while that step's loss (computed
  // before the update) is still finite: the check before writing must catch it.
  net::TrainOptions o = tiny(1);
  o.checkpoint = dir.file("model.sppc");
  net::Trainer(ctx, o, source).run();
  net::Checkpoint c = net::read_checkpoint(o.checkpoint);
  std::fill(c.state.adam_v.begin(), c.state.adam_v.end(), std::numeric_limits<float>::quiet_NaN());
  net::write_checkpoint(o.checkpoint, c);
  const auto before = bytes_of(o.checkpoint);
  o.resume = true;
  o.epochs = 0;
  o.max_steps = 4;  // one step
  net::Trainer trainer(ctx, o, source);
  try {
    trainer.run();
    FAIL() << "NaN parameters were accepted";
  } catch (const net::DivergedError& e) {
    EXPECT_EQ(e.step, 4u);
    EXPECT_NE(std::string(e.what()).find("non-finite parameters"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes_of(o.checkpoint), before);
}

}  // namespace
}  // namespace sppnet::test
