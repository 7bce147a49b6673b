#pragma once
// Tracks from pairwise matches: every (view, keypoint) is a node, every verified match joins two nodes
// (union–find), and each connected set is a track. A set holding two keypoints of one view is inconsistent —
// some match in it is wrong and nothing says which — so it is dropped whole rather than guessed at.
#include <cstddef>
#include <vector>

#include "synth/sfm/feature_matching.h"
#include "synth/sfm/pair_selection.h"
#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

struct PairMatches {
  ImagePair pair;                     // views pair.a and pair.b
  std::vector<FeatureMatch> matches;  // keypoint of view a, keypoint of view b
};

struct TrackCounts {
  std::size_t tracks = 0;        // consistent tracks returned (≥ 2 views each)
  std::size_t inconsistent = 0;  // dropped: two keypoints of one view
};

// Tracks as observations sorted by view, ordered by their first observation. `keypoints_per_view[v]` bounds the
// keypoint indices of view v; a match outside them is std::out_of_range.
std::vector<std::vector<Observation>> build_tracks(const std::vector<std::size_t>& keypoints_per_view,
                                                   const std::vector<PairMatches>& matches,
                                                   TrackCounts* counts = nullptr);

}  // namespace sppnet::synth::mapping
