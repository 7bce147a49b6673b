#include "synth/synthesis/duplicate_filter.h"

#include <cmath>

namespace sppnet::synth {

DuplicateFilter::DuplicateFilter(double distance, double angle_deg)
    : distance_(distance > 0 ? distance : 1e-12), cos_half_angle_(std::cos(0.5 * angle_deg * M_PI / 180.0)) {}

uint64_t DuplicateFilter::key(int64_t x, int64_t y, int64_t z) const {
  return (uint64_t(x) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(y) * 0xC2B2AE3D27D4EB4Full) ^ (uint64_t(z) * 0x165667B19E3779F9ull);
}

bool DuplicateFilter::repeats(const Pose& pose) const {
  const Eigen::Vector3d g = (pose.c / distance_).array().floor();
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        auto it = cells_.find(key(int64_t(g.x()) + dx, int64_t(g.y()) + dy, int64_t(g.z()) + dz));
        if (it == cells_.end()) continue;
        for (const Pose& p : it->second) {
          // Rotation angle θ between the two: |⟨q, q'⟩| = cos(θ/2).
          if ((p.c - pose.c).norm() <= distance_ && std::abs(p.q.dot(pose.q)) >= cos_half_angle_) return true;
        }
      }
  return false;
}

void DuplicateFilter::add(const Pose& pose) {
  const Eigen::Vector3d g = (pose.c / distance_).array().floor();
  cells_[key(int64_t(g.x()), int64_t(g.y()), int64_t(g.z()))].push_back(pose);
}

bool DuplicateFilter::add_unless_repeat(const Pose& pose) {
  if (repeats(pose)) return false;
  add(pose);
  return true;
}

}  // namespace sppnet::synth
