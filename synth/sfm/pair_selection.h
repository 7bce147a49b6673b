#pragma once
// Which training images to match when the poses are known: each image with its nearest images by camera centre,
// skipping those that look too differently to share features. Matching all pairs costs n² and mostly finds
// nothing; a camera's neighbours along a path see the same surfaces.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

struct PairSelectionOptions {
  int neighbours = 8;               // k nearest (by camera centre) taken per image
  double max_view_angle_deg = 60;   // viewing directions must differ by less than this
};

// Two images to match; always a < b.
struct ImagePair {
  uint32_t a = 0, b = 0;
  bool operator==(const ImagePair&) const = default;
  auto operator<=>(const ImagePair&) const = default;
};

// The direction a camera looks along in world coordinates: Rᵀ·(0, 0, 1).
Eigen::Vector3d viewing_direction(const Pose& pose);

// For each image its `neighbours` nearest images (ties by index) among those whose viewing direction differs by
// less than the limit; the union of these pairs, each once, sorted.
std::vector<ImagePair> select_pairs(const std::vector<Pose>& poses, const PairSelectionOptions& options = {});

}  // namespace sppnet::synth::mapping
