#pragma once
// A query view's keypoints reduced to those that match a map point by descriptor (map_matcher.h: Lowe's ratio
// test against the map's observations). `eval --keypoints map-matched` uses it to measure how much of a model's
// error on real images comes from the keypoints the map does not explain: the features of an off-path view that
// no training image triangulated, which the synthetic views (projected map points plus the paper's outliers) hold
// far fewer of. It costs a kd-tree search per keypoint, the price of the geometric baseline's matching, so it is a
// diagnostic, not part of SPP-Net's matching-free prediction.
#include <cstddef>
#include <span>
#include <vector>

#include "apps/evaluation/map_matcher.h"
#include "synth/core/scene.h"

namespace sppnet::apps {

struct MatchedKeypoints {
  std::vector<synth::View> views;  // the input views, keypoints reduced to the matched ones, in their order
  std::size_t keypoints = 0;       // keypoints of the input views
  std::size_t kept = 0;            // of those, matched to a map point
};

// In parallel over views (OpenCV's threads); the result is the same as one view at a time.
MatchedKeypoints keep_map_matched_keypoints(const MapMatcher& matcher, std::span<const synth::View> views);

}  // namespace sppnet::apps
