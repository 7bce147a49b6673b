#pragma once
// A surface stand-in for the SfM cloud, for the visibility reasoning the paper lacks: every map point becomes an
// oriented disc (Embree's RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT) whose normal is the smallest principal direction
// of its nearest neighbours, turned to face the cameras that observed the point, and whose radius is a multiple of
// the mean distance to those neighbours, so that neighbouring discs overlap into a surface where the cloud is
// dense. Sparse parts leave holes: the proxy can only say "blocked" where the cloud has evidence of a surface.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <embree3/rtcore.h>

#include "synth/core/scene.h"
#include "synth/synthesis/point_index.h"
#include "synth/synthesis/synthesis_options.h"

namespace sppnet::synth {

struct Disc {
  Eigen::Vector3f centre, normal;  // normal unit, facing the observing cameras
  float radius = 0;
};

// One disc per map point (the map's training views give the observing cameras).
std::vector<Disc> build_discs(const Map& map, const PointIndex& index, const OcclusionOptions& options);

class SurfaceProxy {
 public:
  explicit SurfaceProxy(std::vector<Disc> discs);
  ~SurfaceProxy();
  SurfaceProxy(const SurfaceProxy&) = delete;
  SurfaceProxy& operator=(const SurfaceProxy&) = delete;

  const std::vector<Disc>& discs() const { return discs_; }

  // Whether the segment from `from` to map point `point` is blocked before it reaches the point's own disc (the
  // last 2 disc radii of the segment are not tested, so the point's own surface never hides it). Thread-safe.
  bool blocked(const Eigen::Vector3f& from, uint32_t point) const;
  // Whether the segment from `from` to `to` meets any disc. Thread-safe.
  bool blocked_segment(const Eigen::Vector3f& from, const Eigen::Vector3f& to) const;

  // Whether `centre` lies inside a structure: of `rays` directions spread evenly over the sphere, more than
  // `back_fraction` of those that hit a disc first meet its back face (and at least a quarter of them hit).
  bool inside(const Eigen::Vector3f& centre, uint32_t rays, double back_fraction) const;

 private:
  std::vector<Disc> discs_;
  RTCScene scene_ = nullptr;
};

}  // namespace sppnet::synth
