// Sharded synthesis: the union of the shards, merged, is the one-process result; shard files round-trip; a
// missing, repeated or foreign shard is refused by name.
#include <gtest/gtest.h>

#include "synth/core/format_error.h"
#include "synth/synthesis/synthesis_shard.h"
#include "synth/synthesis/synthesizer.h"
#include "tests/synth/synthesis_fixture.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

// Repeats wide enough that the repeat test (which depends on candidate order) drops many candidates.
SynthesisOptions with_repeats() {
  SynthesisOptions o = test::small_run(2);
  o.pruning.duplicate_m = 0.6;
  o.pruning.duplicate_deg = 25;
  return o;
}

std::vector<SynthesisShard> make_shards(const Map& map, SynthesisOptions o, uint32_t shards) {
  std::vector<SynthesisShard> out;
  for (uint32_t i = 0; i < shards; ++i) {
    o.shard = i, o.shards = shards;
    SynthesisShard s{i, shards, o.seed, synthesis_settings_fingerprint(o), {}, {}};
    s.views = synthesize_views(map, o, &s.summary);
    out.push_back(std::move(s));
  }
  return out;
}

void expect_same_counts(const SynthesisSummary& a, const SynthesisSummary& b) {
  EXPECT_EQ(a.candidates, b.candidates);
  EXPECT_EQ(a.removed_duplicate, b.removed_duplicate);
  EXPECT_EQ(a.removed_near_cloud, b.removed_near_cloud);
  EXPECT_EQ(a.removed_inside, b.removed_inside);
  EXPECT_EQ(a.removed_spread, b.removed_spread);
  EXPECT_EQ(a.kept, b.kept);
  EXPECT_EQ(a.projected, b.projected);
  EXPECT_EQ(a.outliers, b.outliers);
  EXPECT_EQ(a.homography, b.homography);
  EXPECT_EQ(a.occluded, b.occluded);
  EXPECT_EQ(a.homography_views, b.homography_views);
  EXPECT_EQ(a.min_keypoints, b.min_keypoints);
  EXPECT_EQ(a.uncovered, b.uncovered);
  EXPECT_EQ(a.outlier_fraction, b.outlier_fraction);
  EXPECT_EQ(a.max_keypoints, b.max_keypoints);
}

TEST(SynthesisShards, TheirUnionIsTheOneProcessResult) {
  const Map map = test::corridor();
  SynthesisSummary whole;
  const auto one = synthesize_views(map, with_repeats(), &whole);
  ASSERT_GT(whole.removed_duplicate, 5u);
  ASSERT_GT(one.size(), 10u);
  for (uint32_t n : {2u, 3u, 7u}) {
    SCOPED_TRACE("shards: " + std::to_string(n));
    std::vector<SynthesisShard> shards = make_shards(map, with_repeats(), n);
    for (const SynthesisShard& s : shards) EXPECT_LT(s.views.size(), one.size());
    std::reverse(shards.begin(), shards.end());  // the order shards arrive in does not matter
    SynthesisSummary merged;
    EXPECT_EQ(merge_synthesis_shards(shards, "test", &merged), one);
    expect_same_counts(merged, whole);
  }
}

TEST(SynthesisShards, ShardFilesRoundTrip) {
  const test::TempDir dir;
  const Map map = test::corridor();
  const SynthesisShard s = make_shards(map, with_repeats(), 3)[1];
  const std::string path = dir.file(synthesis_shard_file(1, 3));
  EXPECT_EQ(synthesis_shard_file(1, 3), "synth-shard-1-of-3.views");
  write_synthesis_shard(path, map, s);
  const SynthesisShard back = read_synthesis_shard(path, map);
  EXPECT_EQ(back.shard, 1u);
  EXPECT_EQ(back.shards, 3u);
  EXPECT_EQ(back.seed, s.seed);
  EXPECT_EQ(back.views, s.views);
  expect_same_counts(back.summary, s.summary);
  EXPECT_EQ(back.summary.seconds, s.summary.seconds);
}

TEST(SynthesisShards, AMissingRepeatedOrForeignShardIsRefused) {
  const Map map = test::corridor();
  const std::vector<SynthesisShard> shards = make_shards(map, with_repeats(), 3);
  auto message = [](std::vector<SynthesisShard> s) {
    try {
      merge_synthesis_shards(std::move(s), "WS");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({shards[0], shards[2]}).find("no shard 1/3"), std::string::npos) << message({shards[0], shards[2]});
  EXPECT_NE(message({shards[0], shards[1], shards[1]}).find("shard 1/3 twice"), std::string::npos);
  SynthesisOptions other = with_repeats();
  other.seed = 9;
  std::vector<SynthesisShard> mixed = shards;
  mixed[2] = make_shards(map, other, 3)[2];
  EXPECT_NE(message(mixed).find("of another run"), std::string::npos) << message(mixed);
  // The same seed and candidates, other realism settings: still another run's shard.
  SynthesisOptions noiseless = with_repeats();
  noiseless.realism.descriptor_noise = false;
  noiseless.realism.outlier_fraction = 0.9;
  mixed[2] = make_shards(map, noiseless, 3)[2];
  EXPECT_NE(message(mixed).find("of another run"), std::string::npos) << message(mixed);
  EXPECT_NE(message({}).find("WS"), std::string::npos);
}

// A shard is read only against the map it was made from: the same counts with moved points are another map.
TEST(SynthesisShards, AShardOfAnotherMapWithTheSameCountsIsRefused) {
  const test::TempDir dir;
  const Map map = test::corridor();
  const std::string path = dir.file(synthesis_shard_file(0, 2));
  write_synthesis_shard(path, map, make_shards(map, with_repeats(), 2)[0]);
  Map moved = map;
  for (MapPoint& p : moved.points) p.xyz += Eigen::Vector3d(3, -2, 1);
  const FormatError e = test::expect_format_error([&] { read_synthesis_shard(path, moved); });
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.found(), "a shard of another map");
}

TEST(SynthesisShards, AShardOutsideItsCountIsBadInput) {
  SynthesisOptions o = with_repeats();
  o.shard = 2, o.shards = 2;
  EXPECT_THROW(synthesize_views(test::corridor(), o), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::synth
