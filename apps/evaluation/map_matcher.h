#pragma once
// Descriptor matching of a view's keypoints against an SfM map, the first half of the geometric baseline
// (`eval --baseline pnp`, the paper's "Active Search" column). Every observation of a map point lends the point
// its SIFT descriptor (the map's tracks point into the training views' keypoints), so a point seen in five views
// has five descriptors in one FLANN kd-tree (L2 on floats). A keypoint matches a point when its nearest descriptor
// belongs to that point and is closer than `ratio` × the nearest descriptor of any OTHER point (Lowe's test; two
// descriptors of the same point are not rivals, however many there are). Each point keeps only its closest keypoint.
//
// Descriptors that are all zeros (views imported without SIFT) take no part, on either side. Building the tree is
// seeded, and a search has no randomness, so the matches depend on the map, the view and the options only; `match`
// may run on several threads at once.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

#include "synth/core/scene.h"

namespace sppnet::apps {

struct MatcherOptions {
  double ratio = 0.8;       // Lowe's ratio of the distances to the nearest and the nearest other point
  int trees = 4;            // randomised kd-trees
  int checks = 64;          // leaves a search visits: more is closer to exact and slower
  int neighbours = 8;       // descriptors a search returns first, among which the nearest other point is looked for
  uint64_t seed = 0;        // of the trees' random split choices
};

struct DescriptorMatch {
  uint32_t keypoint = 0;    // index into the view's keypoints
  uint32_t point = 0;       // index into Map::points
  float distance = 0;       // L2 between the descriptors
};

class MapMatcher {
 public:
  // std::invalid_argument when no map point has an observation with a descriptor.
  explicit MapMatcher(const synth::Map& map, const MatcherOptions& options = {});
  ~MapMatcher();

  // Matches in the order of the view's keypoints.
  std::vector<DescriptorMatch> match(const synth::View& view) const;

  std::size_t descriptors() const { return point_of_.size(); }

 private:
  // Squared distance from `query` to the nearest descriptor of a point other than `point`, given its first
  // neighbours (one row each; `total` descriptors in all); searches further when they are all `point`'s.
  double nearest_other_point(const cv::Mat& query, uint32_t point, cv::Mat indices, cv::Mat squared, int total) const;

  MatcherOptions opt_;
  cv::Mat descriptors_;              // one row per indexed observation, CV_32F, 128 columns
  std::vector<uint32_t> point_of_;   // row → map point
  std::unique_ptr<cv::flann::Index> index_;
};

// Whether a keypoint carries a SIFT descriptor (not all zeros).
bool has_descriptor(const synth::Keypoint& k);

// Whether any map point has an observation with a descriptor: what a MapMatcher needs to be built.
bool map_has_descriptors(const synth::Map& map);

}  // namespace sppnet::apps
