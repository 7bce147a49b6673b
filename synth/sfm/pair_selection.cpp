#include "synth/sfm/pair_selection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

namespace sppnet::synth::mapping {

Eigen::Vector3d viewing_direction(const Pose& pose) { return pose.rotation().transpose() * Eigen::Vector3d::UnitZ(); }

std::vector<ImagePair> select_pairs(const std::vector<Pose>& poses, const PairSelectionOptions& options) {
  const double min_cos = std::cos(options.max_view_angle_deg * std::numbers::pi / 180);
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(poses.size());
  for (const Pose& p : poses) directions.push_back(viewing_direction(p));

  std::vector<ImagePair> pairs;
  std::vector<std::pair<double, uint32_t>> candidates;
  for (uint32_t i = 0; i < poses.size(); ++i) {
    candidates.clear();
    for (uint32_t j = 0; j < poses.size(); ++j) {
      // Strictly less than the limit: cos(angle) > cos(limit).
      if (j == i || directions[i].dot(directions[j]) <= min_cos) continue;
      candidates.emplace_back((poses[i].c - poses[j].c).squaredNorm(), j);
    }
    const std::size_t k = std::min<std::size_t>(candidates.size(), std::max(0, options.neighbours));
    std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(k), candidates.end());
    for (std::size_t n = 0; n < k; ++n) {
      const uint32_t j = candidates[n].second;
      pairs.push_back({std::min(i, j), std::max(i, j)});
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace sppnet::synth::mapping
