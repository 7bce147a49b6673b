// Tracks by union–find: matches chain into tracks across views, separate features stay apart, and a set that
// would hold two keypoints of one view is dropped whole.
#include <stdexcept>

#include <gtest/gtest.h>

#include "synth/sfm/tracks.h"

namespace sppnet::test {
namespace {

using synth::Observation;
using synth::mapping::PairMatches;
using Track = std::vector<Observation>;

TEST(MappingTracks, ChainsMergeAcrossViews) {
  // View 0 kp 2 ↔ view 1 kp 5 ↔ view 2 kp 0, and view 0 kp 1 ↔ view 2 kp 3 (seen from 0 and 2 only).
  const std::vector<PairMatches> matches = {
      {{0, 1}, {{2, 5}}},
      {{1, 2}, {{5, 0}}},
      {{0, 2}, {{1, 3}}},
  };
  synth::mapping::TrackCounts counts;
  const auto tracks = synth::mapping::build_tracks({4, 6, 4}, matches, &counts);
  EXPECT_EQ(tracks, (std::vector<Track>{{{0, 1}, {2, 3}}, {{0, 2}, {1, 5}, {2, 0}}}));
  EXPECT_EQ(counts.tracks, 2u);
  EXPECT_EQ(counts.inconsistent, 0u);

  // The same match found twice (both directions of a loop) changes nothing.
  std::vector<PairMatches> again = matches;
  again.push_back({{0, 2}, {{2, 0}}});
  EXPECT_EQ(synth::mapping::build_tracks({4, 6, 4}, again), tracks);
}

TEST(MappingTracks, ATrackWithTwoKeypointsOfOneViewIsDropped) {
  // 0:0 ↔ 1:0 ↔ 2:0 ↔ 0:3 closes a loop onto another keypoint of view 0; 0:1 ↔ 1:1 is fine.
  const std::vector<PairMatches> matches = {
      {{0, 1}, {{0, 0}, {1, 1}}},
      {{1, 2}, {{0, 0}}},
      {{0, 2}, {{3, 0}}},
  };
  synth::mapping::TrackCounts counts;
  const auto tracks = synth::mapping::build_tracks({4, 2, 1}, matches, &counts);
  EXPECT_EQ(tracks, (std::vector<Track>{{{0, 1}, {1, 1}}}));
  EXPECT_EQ(counts.tracks, 1u);
  EXPECT_EQ(counts.inconsistent, 1u);
}

TEST(MappingTracks, NoMatchesNoTracksAndBadIndicesAreRefused) {
  EXPECT_TRUE(synth::mapping::build_tracks({3, 3}, {}).empty());
  EXPECT_THROW(synth::mapping::build_tracks({3, 3}, {{{0, 1}, {{0, 3}}}}), std::out_of_range);
  EXPECT_THROW(synth::mapping::build_tracks({3, 3}, {{{0, 2}, {{0, 0}}}}), std::out_of_range);
}

}  // namespace
}  // namespace sppnet::test
