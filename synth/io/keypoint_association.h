#pragma once
// Linking a map's observations to extracted SIFT keypoints, for models that carry positions but no
// descriptors (NVM, COLMAP without its database). An observation takes the extracted keypoint nearest to its
// measured position if that lies within `radius` pixels (default 2 px: SfM measurements are SIFT positions
// refined or re-estimated by the SfM tool, so a true match sits well under a pixel away, while neighbouring
// features seldom come this close). Observations without a keypoint within the radius leave their tracks;
// several observations may name one keypoint.
#include <cstddef>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth {

inline constexpr double kAssociationRadiusPx = 2.0;

struct AssociationCounts {
  std::size_t observations = 0;  // observations before
  std::size_t matched = 0;       // observations that found a keypoint (and stay)
};

// Replaces each view's keypoints by `extracted[view]` and relinks every observation, as described above.
// std::invalid_argument when `extracted` does not have one list per view.
AssociationCounts associate_observations(Map& map, std::vector<std::vector<Keypoint>> extracted,
                                         double radius = kAssociationRadiusPx);

// Index of the keypoint nearest to (x, y) within `radius`, or −1. Linear; for tests and single queries.
long nearest_keypoint(const std::vector<Keypoint>& keypoints, double x, double y, double radius);

}  // namespace sppnet::synth
