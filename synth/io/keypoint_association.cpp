#include "synth/io/keypoint_association.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace sppnet::synth {

namespace {

// Keypoints bucketed in square cells of side `radius`, so a query looks at 3×3 cells only.
class KeypointGrid {
 public:
  KeypointGrid(const std::vector<Keypoint>& keypoints, double radius) : keypoints_(keypoints), cell_(radius) {
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
      cells_[key(cell_of(keypoints[i].x), cell_of(keypoints[i].y))].push_back(static_cast<uint32_t>(i));
    }
  }

  long nearest(double x, double y) const {
    long best = -1;
    double best_d2 = cell_ * cell_;
    const long cx = cell_of(x), cy = cell_of(y);
    for (long gy = cy - 1; gy <= cy + 1; ++gy) {
      for (long gx = cx - 1; gx <= cx + 1; ++gx) {
        const auto it = cells_.find(key(gx, gy));
        if (it == cells_.end()) continue;
        for (uint32_t i : it->second) {
          const double dx = keypoints_[i].x - x, dy = keypoints_[i].y - y;
          const double d2 = dx * dx + dy * dy;
          // Ties go to the lower index, so the result does not depend on bucket order.
          if (d2 < best_d2 || (d2 == best_d2 && (best < 0 || static_cast<long>(i) < best))) {
            best_d2 = d2;
            best = i;
          }
        }
      }
    }
    return best;
  }

 private:
  long cell_of(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  static uint64_t key(long gx, long gy) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(gx)) << 32) | static_cast<uint32_t>(gy);
  }
  const std::vector<Keypoint>& keypoints_;
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

}  // namespace

long nearest_keypoint(const std::vector<Keypoint>& keypoints, double x, double y, double radius) {
  long best = -1;
  double best_d2 = radius * radius;
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const double dx = keypoints[i].x - x, dy = keypoints[i].y - y;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2 || (d2 == best_d2 && best < 0)) {
      best_d2 = d2;
      best = static_cast<long>(i);
    }
  }
  return best;
}

AssociationCounts associate_observations(Map& map, std::vector<std::vector<Keypoint>> extracted, double radius) {
  if (extracted.size() != map.views.size()) {
    throw std::invalid_argument("associate_observations: " + std::to_string(extracted.size()) +
                                " keypoint lists for " + std::to_string(map.views.size()) + " views");
  }
  if (!(radius > 0)) throw std::invalid_argument("associate_observations: the radius must be positive");
  std::vector<KeypointGrid> grids;
  grids.reserve(extracted.size());
  for (const auto& k : extracted) grids.emplace_back(k, radius);

  AssociationCounts n;
  for (MapPoint& p : map.points) {
    std::vector<Observation> kept;
    kept.reserve(p.track.size());
    for (const Observation& o : p.track) {
      ++n.observations;
      const std::vector<Keypoint>& old = map.views.at(o.view).keypoints;
      const Keypoint& measured = old.at(o.keypoint);
      const long k = grids[o.view].nearest(measured.x, measured.y);
      if (k < 0) continue;
      kept.push_back(Observation{o.view, static_cast<uint32_t>(k)});
      ++n.matched;
    }
    p.track = std::move(kept);
  }
  for (std::size_t v = 0; v < map.views.size(); ++v) map.views[v].keypoints = std::move(extracted[v]);
  return n;
}

}  // namespace sppnet::synth
