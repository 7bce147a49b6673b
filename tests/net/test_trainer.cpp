// The trainer on a dozen synthetic views (random keypoints in a 640×480 image, random poses): the loss falls,
// a seed repeats its losses exactly, a resumed run continues exactly, and a NaN stops training without
// touching the last good checkpoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "net/checkpoint.h"
#include "net/trainer.h"
#include "tests/support/random_views.h"
#include "tests/support/vulkan_test.h"
#include "tests/synth/temp_dir.h"

namespace sppnet::test {
namespace {

net::TrainOptions tiny(uint32_t epochs) {
  net::TrainOptions o;
  o.config.grid = 16;
  o.config.width = 1.0 / 16;
  o.batch = 4;
  o.epochs = epochs;
  o.lr = 3e-3f;
  o.seed = 21;
  return o;
}

std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Bit-for-bit equality of the loss terms of two runs' epochs.
void expect_same_losses(const std::vector<net::EpochLog>& a, const std::vector<net::EpochLog>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].epoch, b[i].epoch);
    EXPECT_EQ(a[i].step, b[i].step);
    EXPECT_EQ(std::memcmp(&a[i].loss, &b[i].loss, sizeof(double)), 0) << a[i].loss << " vs " << b[i].loss;
    EXPECT_EQ(std::memcmp(&a[i].t_term, &b[i].t_term, sizeof(double)), 0) << "epoch " << a[i].epoch;
    EXPECT_EQ(std::memcmp(&a[i].q_term, &b[i].q_term, sizeof(double)), 0) << "epoch " << a[i].epoch;
  }
}

class TrainerTest : public VulkanTest {
 protected:
  TempDir dir;
  std::vector<synth::View> views = random_views(12, 4);
};

TEST_F(TrainerTest, LossFallsOverEpochs) {
  net::TrainOptions o = tiny(8);
  o.log_csv = dir.file("train.csv");
  net::Trainer trainer(ctx, o, views);
  EXPECT_EQ(trainer.batches_per_epoch(), 3u);
  int told = 0;
  const auto logs = trainer.run([&](const net::EpochLog&) { ++told; });
  ASSERT_EQ(logs.size(), 8u);
  EXPECT_EQ(told, 8);
  EXPECT_EQ(logs.back().step, 24u);
  EXPECT_LT(logs.back().loss, logs.front().loss);
  EXPECT_LT(logs.back().t_term, logs.front().t_term);
  // The CSV: a header and one line per epoch.
  std::ifstream csv(o.log_csv);
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "epoch,step,loss,t_term,q_term,lr,seconds");
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 8);
}

TEST_F(TrainerTest, SameSeedGivesIdenticalLosses) {
  const net::TrainOptions o = tiny(2);
  const auto a = net::Trainer(ctx, o, views).run();
  const auto b = net::Trainer(ctx, o, views).run();
  expect_same_losses(a, b);
  net::TrainOptions other = o;
  other.seed = 22;
  const auto c = net::Trainer(ctx, other, views).run();
  EXPECT_NE(c[0].loss, a[0].loss);
}

TEST_F(TrainerTest, ResumingContinuesExactlyAsAnUninterruptedRun) {
  const auto whole = net::Trainer(ctx, tiny(4), views).run();

  net::TrainOptions first = tiny(2);
  first.checkpoint = dir.file("model.sppc");
  first.log_csv = dir.file("train.csv");
  const auto head = net::Trainer(ctx, first, views).run();
  net::TrainOptions rest = first;
  rest.epochs = 4;
  rest.resume = true;
  rest.seed = 999;  // ignored: a resumed run continues its checkpoint's streams
  net::Trainer resumed(ctx, rest, views);
  EXPECT_EQ(resumed.start_epoch(), 2u);
  const auto tail = resumed.run();

  std::vector<net::EpochLog> joined = head;
  joined.insert(joined.end(), tail.begin(), tail.end());
  expect_same_losses(joined, whole);
  EXPECT_EQ(net::read_checkpoint(first.checkpoint).epoch, 4u);
  std::ifstream csv(first.log_csv);
  const auto lines = std::count(std::istreambuf_iterator<char>(csv), {}, '\n');
  EXPECT_EQ(lines, 5);  // header + 4 epochs
}

TEST_F(TrainerTest, ResumingWithAnotherConfigurationIsRefused) {
  net::TrainOptions o = tiny(1);
  o.checkpoint = dir.file("model.sppc");
  net::Trainer(ctx, o, views).run();
  o.epochs = 2;
  o.resume = true;
  o.config.pooling = net::Pooling::Single;
  EXPECT_THROW(net::Trainer(ctx, o, views), net::CheckpointError);
}

TEST_F(TrainerTest, NanLossStopsAndKeepsTheLastGoodCheckpoint) {
  net::TrainOptions o = tiny(1);
  o.checkpoint = dir.file("model.sppc");
  net::Trainer(ctx, o, views).run();
  const auto good = bytes_of(o.checkpoint);

  std::vector<synth::View> poisoned = views;
  poisoned[5].pose.c.x() = std::numeric_limits<double>::quiet_NaN();
  o.epochs = 3;
  o.resume = true;
  net::Trainer trainer(ctx, o, poisoned);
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
}

TEST_F(TrainerTest, FewerViewsThanOneBatchAreRefused) {
  net::TrainOptions o = tiny(1);
  o.batch = 13;
  EXPECT_THROW(net::Trainer(ctx, o, views), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test
