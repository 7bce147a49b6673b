// Checkpoints: a round trip gives every float and setting back bit for bit (descriptor statistics included); version
// 1 and 2 files are still read (version 1: raw targets, its settings unknown); each kind of damage (foreign file, unknown version, truncation, a flipped byte,
// arrays of another layout) is refused with a message naming the file; changed training settings are listed.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <zlib.h>

#include "net/checkpoint.h"
#include "net/parameters.h"
#include "tests/support/random.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

// Where training stands and how it was trained: a value in every field, none of them a default.
void set_sample_settings(net::Checkpoint& c) {
  c.epoch = 7;
  c.step = 1234;
  c.seed = 0xDEADBEEFCAFEull;
  c.training.lr = 3e-4f;
  c.training.lr_step_epochs = 40;
  c.training.lr_factor = 0.5f;
  c.training.warmup_steps = 25;
  c.training.batch = 17;
  c.training.dropout = 0.25f;
  c.training.weight_decay = 2e-5f;
  c.training.normalised_targets = true;
  c.training.views = 1234567;
  c.frame.centre = Eigen::Vector3d(1e5 + 0.125, -3.5, 7.25);
  c.frame.scale = 2.75;
}

net::Checkpoint sample(const net::ModelConfig& config, uint32_t seed) {
  const net::ParameterLayout layout(config);
  net::Checkpoint c;
  c.config = config;
  set_sample_settings(c);
  c.state.params = random_vector<float>(layout.floats, seed);
  c.state.adam_m = random_vector<float>(layout.floats, seed + 1);
  c.state.adam_v = random_vector<float>(layout.floats, seed + 2, 0.f, 1.f);
  c.state.running_mean = random_vector<float>(layout.stat_floats, seed + 3);
  c.state.running_var = random_vector<float>(layout.stat_floats, seed + 4, 0.f, 2.f);
  return c;
}

net::ModelConfig tiny_config() {
  net::ModelConfig m;
  m.grid = 16;
  m.parameter_multiplier = 1.0 / 16;
  m.pooling = net::Pooling::Multi;
  return m;
}

std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put(const std::string& path, const std::vector<unsigned char>& d) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
}

// Rewrites the trailing CRC-32 so a deliberate edit reaches the checks after the checksum.
void reseal(std::vector<unsigned char>& d) {
  const uint32_t crc = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), d.data(), uInt(d.size() - 4)));
  for (int i = 0; i < 4; ++i) d[d.size() - 4 + i] = static_cast<unsigned char>(crc >> (8 * i));
}

// The message of the CheckpointError `f` throws (a failure when it throws nothing or something else).
template <typename F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const net::CheckpointError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a CheckpointError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected a CheckpointError, nothing was thrown";
  return {};
}

// The checkpoint of tests/net/fixtures/checkpoint_v3.sppc.gz: every value a short pattern of its index, so the
// file compresses to a few kilobytes.
net::Checkpoint patterned_checkpoint() {
  net::ModelConfig config;
  config.grid = 16;
  config.parameter_multiplier = 1.0 / 16;
  config.pooling = net::Pooling::Multi;
  const net::ParameterLayout layout(config);
  net::Checkpoint c;
  c.config = config;
  set_sample_settings(c);
  c.training.lr_step_steps = 400;  // the schedule in steps (flag 2); the epochs' word is then what a read gives back
  c.training.lr_step_epochs = net::TrainingSettings{}.lr_step_epochs;
  auto pattern = [](std::size_t n, int period, float scale, float offset) {
    std::vector<float> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = offset + scale * float(int(i % std::size_t(period)) - period / 2);
    return v;
  };
  c.state.params = pattern(layout.floats, 97, 1.f / 64, 0.f);
  c.state.adam_m = pattern(layout.floats, 89, 1.f / 512, 0.f);
  c.state.adam_v = pattern(layout.floats, 83, 1.f / 4096, 1.f / 8);
  c.state.running_mean = pattern(layout.stat_floats, 13, 1.f / 16, 0.f);
  c.state.running_var = pattern(layout.stat_floats, 11, 1.f / 32, 1.f);
  c.descriptors.mean = pattern(128, 7, 1.f / 64, 0.25f);
  c.descriptors.std = pattern(128, 5, 1.f / 64, 0.125f);
  return c;
}

// The bytes of tests/net/fixtures/checkpoint_v3.sppc.gz were written by the checkpoint code before it was framed by
// synth/core/checked_file.h: today's reader takes every value back, and today's writer gives the same bytes.
std::vector<unsigned char> gunzip(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) return {};
  std::vector<unsigned char> out;
  unsigned char buf[1 << 16];
  for (int n; (n = gzread(f, buf, sizeof buf)) > 0;) out.insert(out.end(), buf, buf + n);
  gzclose(f);
  return out;
}

TEST(CheckpointBytes, AFileWrittenBeforeTheSharedFramingIsReadAndRewrittenByteForByte) {
  const std::vector<unsigned char> old = gunzip(std::string(SPPNET_NET_FIXTURES) + "/checkpoint_v3.sppc.gz");
  ASSERT_EQ(old.size(), 1503316u);
  TempDir dir;
  put(dir.file("old.sppc"), old);
  const net::Checkpoint read = net::read_checkpoint(dir.file("old.sppc"));
  const net::Checkpoint want = patterned_checkpoint();
  EXPECT_EQ(read.version, 3u);
  EXPECT_TRUE(read.training == want.training);
  EXPECT_EQ(read.frame, want.frame);
  EXPECT_EQ(read.seed, want.seed);
  EXPECT_EQ(read.state.params, want.state.params);
  EXPECT_EQ(read.state.adam_v, want.state.adam_v);
  EXPECT_EQ(read.state.running_var, want.state.running_var);
  EXPECT_EQ(read.descriptors.std, want.descriptors.std);
  net::write_checkpoint(dir.file("new.sppc"), want);
  EXPECT_TRUE(bytes_of(dir.file("new.sppc")) == old);
}

class Checkpoint : public ::testing::Test {
 protected:
  TempDir dir;
  std::string path = dir.file("model.sppc");
  void SetUp() override { net::write_checkpoint(path, sample(tiny_config(), 11)); }
  void expect_refused(const std::string& what) {
    const std::string msg = refusal([&] { net::read_checkpoint(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
};

TEST_F(Checkpoint, RoundTripIsBitExact) {
  const net::Checkpoint a = sample(tiny_config(), 11), b = net::read_checkpoint(path);
  EXPECT_EQ(b.config.grid, a.config.grid);
  EXPECT_EQ(b.config.parameter_multiplier, a.config.parameter_multiplier);
  EXPECT_EQ(b.config.pooling, a.config.pooling);
  EXPECT_EQ(b.epoch, a.epoch);
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.version, net::kCheckpointVersion);
  EXPECT_TRUE(b.training == a.training);
  EXPECT_EQ(b.frame, a.frame);
  auto same_bits = [](const std::vector<float>& x, const std::vector<float>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * 4) == 0;
  };
  EXPECT_TRUE(same_bits(b.state.params, a.state.params));
  EXPECT_TRUE(same_bits(b.state.adam_m, a.state.adam_m));
  EXPECT_TRUE(same_bits(b.state.adam_v, a.state.adam_v));
  EXPECT_TRUE(same_bits(b.state.running_mean, a.state.running_mean));
  EXPECT_TRUE(same_bits(b.state.running_var, a.state.running_var));
  // Written atomically: nothing but the checkpoint is left in the folder.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

// The file keeps every tensor layer by layer, as every build before the engine grouped the branches' first
// convolutions did (net/parameters.h), so that older and newer builds read each other's checkpoints.
TEST_F(Checkpoint, TheFileKeepsTheLayerByLayerOrderOfEveryVersion) {
  net::ModelConfig spp = tiny_config();
  spp.pooling = net::Pooling::Spp;
  const net::ParameterLayout memory(spp), file(spp, net::LayoutOrder::LayerByLayer);
  ASSERT_NE(memory.layer("conv2/1").weight, file.layer("conv2/1").weight);
  net::Checkpoint a = sample(spp, 13);
  for (const net::LayerParams& l : memory.layers)  // the padding of a real model: zero
    for (uint32_t i = uint32_t(l.shape.out) * l.ld_in; i < l.ld_out * l.ld_in; ++i) a.state.params[l.weight + i] = 0;
  net::write_checkpoint(path, a);
  const std::vector<unsigned char> d = bytes_of(path);
  const size_t params_at = d.size() - 4 - (3 * size_t(file.floats) + 2 * file.stat_floats) * 4;
  auto file_float = [&](size_t i) {
    float v;
    std::memcpy(&v, &d[params_at + 4 * i], 4);
    return v;
  };
  for (const char* name : {"conv0/1", "conv1/1", "conv2/1", "conv2/2", "fc6"}) {
    EXPECT_EQ(file_float(file.layer(name).weight + 7), a.state.params[memory.layer(name).weight + 7]) << name;
    EXPECT_EQ(file_float(file.layer(name).bias + 1), a.state.params[memory.layer(name).bias + 1]) << name;
  }
  const net::Checkpoint b = net::read_checkpoint(path);
  EXPECT_EQ(b.state.params, a.state.params);
  EXPECT_EQ(b.state.adam_v, a.state.adam_v);
  EXPECT_EQ(b.state.running_var, a.state.running_var);
}

// Version 1 (no training settings, raw targets): the version 2 file without its settings block (bytes 64–127).
std::vector<unsigned char> as_version_1(std::vector<unsigned char> d) {
  d.erase(d.begin() + 64, d.begin() + 128);
  d[4] = 1;
  const uint64_t size = d.size();
  for (int i = 0; i < 8; ++i) d[8 + i] = static_cast<unsigned char>(size >> (8 * i));
  reseal(d);
  return d;
}

TEST_F(Checkpoint, VersionOneIsStillRead) {
  put(path, as_version_1(bytes_of(path)));
  const net::Checkpoint a = sample(tiny_config(), 11), b = net::read_checkpoint(path);
  EXPECT_EQ(b.version, 1u);
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.training.lr, a.training.lr);
  EXPECT_FALSE(b.training.normalised_targets);
  EXPECT_TRUE(b.frame.is_identity());
  EXPECT_EQ(b.state.params, a.state.params);
  EXPECT_EQ(b.state.running_var, a.state.running_var);
  // Only what version 1 knows is compared: its lr and its raw targets.
  net::TrainingSettings wanted = a.training;
  wanted.normalised_targets = false;
  EXPECT_TRUE(net::training_changes(b, wanted).empty());
  wanted.lr = 1e-3f;
  EXPECT_EQ(net::training_changes(b, wanted), std::vector<std::string>{"lr 0.0003 (now 0.001)"});
}

TEST_F(Checkpoint, ChangedTrainingSettingsAreListed) {
  const net::Checkpoint c = net::read_checkpoint(path);
  EXPECT_TRUE(net::training_changes(c, c.training).empty());
  net::TrainingSettings wanted = c.training;
  wanted.batch = 10;
  wanted.lr_step_epochs = 100;
  wanted.normalised_targets = false;
  wanted.warmup_steps = 0;
  const std::vector<std::string> changes = net::training_changes(c, wanted);
  EXPECT_EQ(changes, (std::vector<std::string>{"targets normalised (now raw)", "lr step 40 (now 100)",
                                               "warm-up steps 25 (now 0)", "batch 17 (now 10)"}));
}

TEST_F(Checkpoint, AScheduleInStepsRoundTripsAndIsComparedInSteps) {
  net::Checkpoint a = sample(tiny_config(), 12);
  a.training.lr_step_steps = 400;
  a.training.lr_step_epochs = net::TrainingSettings{}.lr_step_epochs;  // what a read gives back beside steps
  net::write_checkpoint(path, a);
  const net::Checkpoint b = net::read_checkpoint(path);
  EXPECT_TRUE(b.training == a.training);
  EXPECT_EQ(b.training.lr_step_steps, 400u);
  net::TrainingSettings wanted = b.training;
  wanted.lr_step_steps = 300;
  EXPECT_EQ(net::training_changes(b, wanted), std::vector<std::string>{"lr step in steps 400 (now 300)"});
  wanted.lr_step_steps = 0;  // back to epochs
  EXPECT_EQ(net::training_changes(b, wanted), std::vector<std::string>{"lr step in steps 400 (now 0)"});
}

// A checkpoint inside a log row's window carries the row's sums, as version 4; one without stays version 3.
TEST_F(Checkpoint, APartialLogRowRoundTripsAsVersionFour) {
  net::Checkpoint a = sample(tiny_config(), 11);
  a.partial_log = {3, 61.25, 2.5, 0.875, 1.5};
  net::write_checkpoint(path, a);
  const net::Checkpoint b = net::read_checkpoint(path);
  EXPECT_EQ(b.version, net::kCheckpointVersionWithPartialLog);
  EXPECT_EQ(b.partial_log, a.partial_log);
  EXPECT_EQ(b.state.params, a.state.params);
  a.partial_log = {};
  net::write_checkpoint(path, a);
  EXPECT_EQ(net::read_checkpoint(path).version, net::kCheckpointVersion);
  a.partial_log = {a.step + 1, 1, 1, 1, 1};  // more steps than the checkpoint has done
  net::write_checkpoint(path, a);
  expect_refused("a partial log row of 1 to 1234 steps");
}

TEST_F(Checkpoint, UnknownFlagsAreRefused) {
  auto d = bytes_of(path);
  d[116] = 8;  // the flags word: bits 0 (normalised targets), 1 (lr step in steps), 2 (descriptor statistics)
  reseal(d);
  put(path, d);
  expect_refused("flags 0 to 7");
}

net::DescriptorStandardisation sample_statistics() {
  net::DescriptorStandardisation s;
  s.mean = random_vector<float>(128, 21, 0.f, 0.4f);
  s.std = random_vector<float>(128, 22, 0.05f, 0.2f);
  return s;
}

TEST_F(Checkpoint, DescriptorStatisticsRoundTripAfterTheHeader) {
  const auto plain = bytes_of(path);
  net::Checkpoint a = sample(tiny_config(), 11);
  a.descriptors = sample_statistics();
  net::write_checkpoint(path, a);
  const auto d = bytes_of(path);
  EXPECT_EQ(d.size(), plain.size() + 2 * 128 * 4);
  const net::Checkpoint b = net::read_checkpoint(path);
  EXPECT_EQ(b.version, 3u);
  EXPECT_TRUE(b.descriptors == a.descriptors);
  EXPECT_EQ(b.state.params, a.state.params);
  EXPECT_EQ(b.state.running_var, a.state.running_var);
  float first_mean;
  std::memcpy(&first_mean, &d[128], 4);
  EXPECT_EQ(first_mean, a.descriptors.mean[0]);
  EXPECT_FALSE(net::read_checkpoint(path).descriptors.mean.empty());
}

TEST_F(Checkpoint, VersionTwoIsReadWithoutDescriptorStatistics) {
  auto d = bytes_of(path);
  d[4] = 2;
  reseal(d);
  put(path, d);
  const net::Checkpoint b = net::read_checkpoint(path);
  EXPECT_EQ(b.version, 2u);
  EXPECT_FALSE(b.descriptors.enabled());
  EXPECT_EQ(b.state.params, sample(tiny_config(), 11).state.params);
  // Version 2 had no such flag: a file claiming one is damaged, not read as version 3.
  d[116] |= 4;
  reseal(d);
  put(path, d);
  expect_refused("flags 0 to 3");
}

TEST_F(Checkpoint, DescriptorStatisticsOfNoSpreadAreRefused) {
  net::Checkpoint a = sample(tiny_config(), 11);
  a.descriptors = sample_statistics();
  a.descriptors.std[5] = 0;
  EXPECT_NE(refusal([&] { net::write_checkpoint(path, a); }).find("positive deviation"), std::string::npos);
  a.descriptors.std[5] = 0.1f;
  net::write_checkpoint(path, a);
  auto d = bytes_of(path);
  const float zero = 0;
  std::memcpy(&d[128 + 128 * 4 + 5 * 4], &zero, 4);  // deviation 5
  reseal(d);
  put(path, d);
  expect_refused("positive deviation");
}

TEST_F(Checkpoint, AFrameOfNoScaleIsRefused) {
  auto d = bytes_of(path);
  const double zero = 0;
  std::memcpy(&d[88], &zero, 8);
  reseal(d);
  put(path, d);
  expect_refused("positive scale");
}

TEST_F(Checkpoint, NonFiniteWeightsAreDetected) {
  net::Checkpoint c = sample(tiny_config(), 5);
  EXPECT_TRUE(net::has_finite_weights(c.state));
  c.state.adam_v[3] = std::numeric_limits<float>::quiet_NaN();  // the optimizer state does not predict
  EXPECT_TRUE(net::has_finite_weights(c.state));
  c.state.params[c.state.params.size() / 2] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(net::has_finite_weights(c.state));
  c = sample(tiny_config(), 5);
  c.state.running_var[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(net::has_finite_weights(c.state));
}

TEST_F(Checkpoint, ForeignFileIsRefused) {
  dir.write("model.sppc", "SPPV\x01\x00\x00\x00 not a checkpoint at all, a view store");
  expect_refused("magic SPPC");
}

TEST_F(Checkpoint, UnknownVersionIsRefused) {
  auto d = bytes_of(path);
  d[4] = 99;
  reseal(d);
  put(path, d);
  expect_refused("version 99");
}

TEST_F(Checkpoint, TruncatedFileIsRefused) {
  auto d = bytes_of(path);
  d.resize(d.size() / 2);
  put(path, d);
  expect_refused("truncated");
  d.resize(10);
  put(path, d);
  expect_refused("truncated");
}

TEST_F(Checkpoint, FlippedByteIsRefusedByTheChecksum) {
  auto d = bytes_of(path);
  d[d.size() / 2] ^= 0x10;
  put(path, d);
  expect_refused("checksum");
}

TEST_F(Checkpoint, ArraysOfAnotherLayoutAreRefused) {
  // A configuration edited to width 0.25 with the checksum made to match: the arrays are the wrong size for it.
  auto d = bytes_of(path);
  const double width = 0.25;
  std::memcpy(&d[24], &width, 8);
  reseal(d);
  put(path, d);
  expect_refused("parameters");
  // Writing arrays that do not fit the configuration is refused too.
  net::Checkpoint c = sample(tiny_config(), 3);
  c.state.adam_v.pop_back();
  const std::string msg = refusal([&] { net::write_checkpoint(dir.file("bad.sppc"), c); });
  EXPECT_NE(msg.find("adam_v"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.sppc")));
}

// Mean bins ride in the pooling word (pooling + 3), so a file from before them reads as max bins; a word beyond
// 11 is refused naming the file.
TEST_F(Checkpoint, MeanBinsRoundTripAndAreTheirOwnConfiguration) {
  for (const net::Pooling levels : {net::Pooling::Spp, net::Pooling::Single, net::Pooling::Multi}) {
    net::ModelConfig mean = tiny_config();
    mean.pooling = levels;
    mean.bin_pooling = net::BinPooling::Mean;
    net::write_checkpoint(path, sample(mean, 13));
    const net::Checkpoint c = net::read_checkpoint(path);
    EXPECT_EQ(c.config.pooling, levels);
    EXPECT_EQ(c.config.bin_pooling, net::BinPooling::Mean);
    EXPECT_NE(net::describe_config(c.config).find("mean bins"), std::string::npos);
    net::ModelConfig max = mean;
    max.bin_pooling = net::BinPooling::Max;
    const std::string msg = refusal([&] { net::require_config(c, max, path); });
    EXPECT_NE(msg.find("one of grid"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(mean bins)"), std::string::npos) << msg;
  }
  auto d = bytes_of(path);
  d[20] = 12;
  reseal(d);
  put(path, d);
  expect_refused("pooling 0 to 11");
}

// The finer finest level rides in the pooling word too (+ 6), beside the levels and the bins, and is the model's own.
TEST_F(Checkpoint, TheFinestLevelRoundTripsWithEveryPoolingAndBins) {
  for (const net::Pooling levels : {net::Pooling::Spp, net::Pooling::Multi}) {
    for (const net::BinPooling bins : {net::BinPooling::Max, net::BinPooling::Mean}) {
      net::ModelConfig finer = tiny_config();
      finer.pooling = levels;
      finer.bin_pooling = bins;
      finer.finest_level = 3;
      net::write_checkpoint(path, sample(finer, 17));
      const net::Checkpoint c = net::read_checkpoint(path);
      EXPECT_EQ(c.config.pooling, levels);
      EXPECT_EQ(c.config.bin_pooling, bins);
      EXPECT_EQ(c.config.finest_level, 3);
      EXPECT_NE(net::describe_config(c.config).find("finest level 3"), std::string::npos);
      net::ModelConfig paper = finer;
      paper.finest_level = net::kPaperFinestLevel;
      const std::string msg = refusal([&] { net::require_config(c, paper, path); });
      EXPECT_NE(msg.find("finest level 3"), std::string::npos) << msg;
    }
  }
}

TEST_F(Checkpoint, ACheckpointOfAnotherConfigurationIsRefused) {
  const net::Checkpoint c = net::read_checkpoint(path);
  EXPECT_NO_THROW(net::require_config(c, tiny_config(), path));
  net::ModelConfig other = tiny_config();
  other.pooling = net::Pooling::Spp;
  const std::string msg = refusal([&] { net::require_config(c, other, path); });
  EXPECT_NE(msg.find("pooling spp"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  other = tiny_config();
  other.grid = 32;
  EXPECT_NE(refusal([&] { net::require_config(c, other, path); }).find("grid 32"), std::string::npos);
}

}  // namespace
}  // namespace sppnet::test
