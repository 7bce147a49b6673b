#include "apps/evaluation/map_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace sppnet::apps {

namespace {

constexpr int kDescriptorSize = 128;

void copy_descriptor(const synth::Keypoint& k, float* row) {
  for (int i = 0; i < kDescriptorSize; ++i) row[i] = float(k.descriptor[std::size_t(i)]);
}

}  // namespace

bool has_descriptor(const synth::Keypoint& k) {
  return std::any_of(k.descriptor.begin(), k.descriptor.end(), [](uint8_t v) { return v != 0; });
}

bool map_has_descriptors(const synth::Map& map) {
  for (const synth::MapPoint& p : map.points)
    for (const synth::Observation& o : p.track)
      if (o.view < map.views.size() && o.keypoint < map.views[o.view].keypoints.size() &&
          has_descriptor(map.views[o.view].keypoints[o.keypoint]))
        return true;
  return false;
}

MapMatcher::MapMatcher(const synth::Map& map, const MatcherOptions& options) : opt_(options) {
  if (!(options.ratio > 0 && options.ratio <= 1) || options.trees < 1 || options.checks < 1 ||
      options.neighbours < 2) {
    throw std::invalid_argument("descriptor matching: ratio in (0, 1], at least one tree and check, and two "
                                "neighbours expected");
  }
  std::size_t rows = 0;
  for (const synth::MapPoint& p : map.points) rows += p.track.size();
  descriptors_.create(int(rows), kDescriptorSize, CV_32F);
  int row = 0;
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    for (const synth::Observation& o : map.points[i].track) {
      if (o.view >= map.views.size() || o.keypoint >= map.views[o.view].keypoints.size()) {
        throw std::invalid_argument("descriptor matching: map point " + std::to_string(i) +
                                    " has an observation outside the map's views");
      }
      const synth::Keypoint& k = map.views[o.view].keypoints[o.keypoint];
      if (!has_descriptor(k)) continue;
      copy_descriptor(k, descriptors_.ptr<float>(row++));
      point_of_.push_back(uint32_t(i));
    }
  }
  if (row == 0) {
    throw std::invalid_argument("descriptor matching: no map point has an observation with a SIFT descriptor "
                                "(was the workspace imported without SIFT?)");
  }
  descriptors_ = descriptors_.rowRange(0, row);
  // The trees' split choices draw from the calling thread's cv::theRNG(): seed it for the build, then give the
  // thread its generator back.
  const cv::RNG saved = cv::theRNG();
  cv::theRNG() = cv::RNG(options.seed);
  index_ = std::make_unique<cv::flann::Index>(descriptors_, cv::flann::KDTreeIndexParams(options.trees),
                                              cvflann::FLANN_DIST_L2);
  cv::theRNG() = saved;
}

MapMatcher::~MapMatcher() = default;

double MapMatcher::nearest_other_point(const cv::Mat& query, uint32_t point, cv::Mat indices, cv::Mat squared,
                                       int total) const {
  // A point seen in many views can fill all k neighbours with its own descriptors: search again with more, up to
  // kMaxNeighbours. A map of one point has no rival at all; past the limit the last distance bounds the rival's
  // from below, which keeps the test conservative.
  constexpr int kMaxNeighbours = 256;
  for (;;) {
    const int k = indices.cols;
    for (int j = 1; j < k; ++j) {
      const int i = indices.at<int>(0, j);
      if (i >= 0 && point_of_[std::size_t(i)] != point) return squared.at<float>(0, j);
    }
    if (k >= total) return std::numeric_limits<double>::infinity();
    if (k >= kMaxNeighbours) return squared.at<float>(0, k - 1);
    const int more = std::min({k * 4, total, kMaxNeighbours});
    indices = cv::Mat(1, more, CV_32S);
    squared = cv::Mat(1, more, CV_32F);
    index_->knnSearch(query, indices, squared, more, cv::flann::SearchParams(std::max(opt_.checks, 2 * more)));
  }
}

std::vector<DescriptorMatch> MapMatcher::match(const synth::View& view) const {
  std::vector<uint32_t> queried;  // keypoints with a descriptor
  for (std::size_t i = 0; i < view.keypoints.size(); ++i) {
    if (has_descriptor(view.keypoints[i])) queried.push_back(uint32_t(i));
  }
  if (queried.empty()) return {};
  cv::Mat queries(int(queried.size()), kDescriptorSize, CV_32F);
  for (std::size_t i = 0; i < queried.size(); ++i) copy_descriptor(view.keypoints[queried[i]], queries.ptr<float>(int(i)));
  const int total = int(point_of_.size());
  const int k = std::min(opt_.neighbours, total);
  cv::Mat indices(queries.rows, k, CV_32S), squared(queries.rows, k, CV_32F);
  index_->knnSearch(queries, indices, squared, k, cv::flann::SearchParams(opt_.checks));

  // The closest keypoint of each point wins; ties go to the lower keypoint index (the order of the loop).
  std::vector<DescriptorMatch> best;
  std::unordered_map<uint32_t, std::size_t> slot_of_point;  // point → its match in `best`
  const double ratio2 = opt_.ratio * opt_.ratio;
  for (int q = 0; q < queries.rows; ++q) {
    if (indices.at<int>(q, 0) < 0) continue;  // FLANN found nothing (not with a non-empty index; kept for safety)
    const uint32_t point = point_of_[std::size_t(indices.at<int>(q, 0))];
    const float nearest2 = squared.at<float>(q, 0);
    const double other2 = nearest_other_point(queries.row(q), point, indices.row(q), squared.row(q), total);
    if (!(double(nearest2) < ratio2 * other2)) continue;
    const DescriptorMatch m{queried[std::size_t(q)], point, std::sqrt(std::max(nearest2, 0.0f))};
    const auto [slot, first] = slot_of_point.try_emplace(point, best.size());
    if (first) {
      best.push_back(m);
    } else if (m.distance < best[slot->second].distance) {
      best[slot->second] = m;
    }
  }
  std::sort(best.begin(), best.end(), [](const auto& a, const auto& b) { return a.keypoint < b.keypoint; });
  return best;
}

}  // namespace sppnet::apps
