#pragma once
// Rays against a scene's rectangles with Embree 3: two triangles per surface in one BVH. Nearest hits for
// camera rays, any-hit tests for shadow rays. Safe to call from several threads at once.
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "synth/render/scene_description.h"

struct RTCDeviceTy;
struct RTCSceneTy;

namespace sppnet::synth::render {

struct RayHit {
  int surface = -1;     // index into the surfaces the caster was built from
  float distance = 0;   // along the (unit) direction
};

class RayCaster {
 public:
  // `threads`: Embree's build threads (0: all cores).
  explicit RayCaster(const std::vector<Surface>& surfaces, int threads = 0);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // The nearest surface the ray meets within (near, far); `direction` must be of unit length.
  std::optional<RayHit> intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near = 0,
                                  float far = std::numeric_limits<float>::infinity()) const;
  // Four rays at once (Embree's packets: coherent rays, e.g. one pixel's samples, cost less together).
  // `valid[i]` false skips ray i, whose hit is then empty.
  void intersect4(const Eigen::Vector3f origin[4], const Eigen::Vector3f direction[4], const bool valid[4],
                  std::optional<RayHit> hits[4]) const;
  void occluded4(const Eigen::Vector3f origin[4], const Eigen::Vector3f direction[4], const float far[4],
                 const bool valid[4], bool occluded[4]) const;
  // Eight rays at once (two pixels' samples; AVX's width).
  void intersect8(const Eigen::Vector3f origin[8], const Eigen::Vector3f direction[8], const bool valid[8],
                  std::optional<RayHit> hits[8]) const;
  void occluded8(const Eigen::Vector3f origin[8], const Eigen::Vector3f direction[8], const float far[8],
                 const bool valid[8], bool occluded[8]) const;

  // Whether any surface lies on the ray within (near, far).
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near = 0,
                float far = std::numeric_limits<float>::infinity()) const;

 private:
  RTCDeviceTy* device_ = nullptr;
  RTCSceneTy* scene_ = nullptr;
};

}  // namespace sppnet::synth::render
