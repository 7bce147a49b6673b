#pragma once
// Putative SIFT matches between two images: exact L2 nearest neighbours (what cv::BFMatcher with NORM_L2 finds),
// Lowe's ratio test and a mutual check.
//
// The distances come from one matrix product per pair (‖a‖² + ‖b‖² − 2·a·b) rather than one distance at a time:
// an order of magnitude faster on a CPU, and exact, since uint8 descriptors make every product and partial sum
// an integer below 2²⁴, which float holds exactly whatever order the product sums in. Equal distances go to the
// lower index, so results never depend on threads or blocking.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

struct MatchingOptions {
  double ratio = 0.8;   // best distance < ratio · second best (Lowe)
  bool mutual = true;   // the best match of b must be a again
};

// A putative correspondence: keypoint `a` of the first image, keypoint `b` of the second.
struct FeatureMatch {
  uint32_t a = 0, b = 0;
  bool operator==(const FeatureMatch&) const = default;
};

// One image's descriptors prepared for matching: as floats, with their squared norms.
struct DescriptorSet {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> descriptors;  // keypoints × 128
  Eigen::VectorXf squared_norms;
  std::size_t size() const { return static_cast<std::size_t>(descriptors.rows()); }
};

DescriptorSet prepare_descriptors(const std::vector<Keypoint>& keypoints);

// Matches ordered by `a`. A keypoint of `first` with fewer than two candidates in `second` cannot pass the ratio
// test and is never matched.
std::vector<FeatureMatch> match_descriptors(const DescriptorSet& first, const DescriptorSet& second,
                                            const MatchingOptions& options = {});

}  // namespace sppnet::synth::mapping
