#pragma once
// Radius and nearest-neighbour queries over the map points, answered by Embree point queries (rtcPointQuery) over
// a user geometry of one degenerate box per point: a BVH, not a scan.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <embree3/rtcore.h>

namespace sppnet::synth {

class PointIndex {
 public:
  explicit PointIndex(std::vector<Eigen::Vector3f> points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  std::size_t size() const { return points_.size(); }
  const Eigen::Vector3f& point(uint32_t i) const { return points_[i]; }

  // Calls visit(i) for every point within `radius` of `centre` (inclusive); visit returns false to stop early.
  // Safe from several threads at once.
  void for_each_within(const Eigen::Vector3f& centre, float radius, const std::function<bool(uint32_t)>& visit) const;

  // The k nearest points to `centre` other than `exclude`, nearest first (fewer when the index is smaller).
  // `start_radius` is the first search radius; it doubles until k points are found.
  std::vector<uint32_t> nearest(const Eigen::Vector3f& centre, uint32_t k, float start_radius,
                                uint32_t exclude = UINT32_MAX) const;

 private:
  std::vector<Eigen::Vector3f> points_;
  RTCScene scene_ = nullptr;
};

}  // namespace sppnet::synth
