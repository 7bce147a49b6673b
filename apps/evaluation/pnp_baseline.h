#pragma once
// The geometric baseline of `eval --baseline pnp` (the paper's "Active Search" column, done simply): a view's
// keypoints are matched to map points by descriptor (map_matcher.h), cv::solvePnPRansac finds the pose from those
// 2D–3D matches (the view's intrinsics with k1, k2; a P3P minimal solver; OpenCV's RANSAC has a fixed seed), and
// cv::solvePnPRefineLM refines it on the inliers. A view with fewer than `min_inliers` matches or inliers is not
// localized: callers count it and give it infinite errors.
#include <cstddef>
#include <span>
#include <vector>

#include "apps/evaluation/map_matcher.h"
#include "synth/core/scene.h"

namespace sppnet::apps {

struct PnpOptions {
  MatcherOptions matching;
  double reprojection_px = 4;   // RANSAC inlier threshold in pixels
  int iterations = 10000;       // RANSAC's upper bound; it stops earlier once `confidence` is reached
  double confidence = 0.999;
  std::size_t min_inliers = 12; // fewer matches or inliers: not localized
};

struct PnpLocalization {
  bool localized = false;
  synth::Pose pose;             // identity when not localized
  std::size_t matches = 0;      // 2D–3D matches after the ratio test
  std::size_t inliers = 0;      // RANSAC inliers (0 when RANSAC did not run)
};

// One view against `map` (the map `matcher` was built from).
PnpLocalization localize_with_pnp(const MapMatcher& matcher, const synth::Map& map, const synth::View& view,
                                  const PnpOptions& options = {});

// Every view, in parallel over views (OpenCV's threads); the result is the same as one view at a time.
std::vector<PnpLocalization> localize_views_with_pnp(const MapMatcher& matcher, const synth::Map& map,
                                                     std::span<const synth::View* const> views,
                                                     const PnpOptions& options = {});

}  // namespace sppnet::apps
