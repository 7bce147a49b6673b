#pragma once
// Embree 3 rays filled in one place: every field set (Embree reads mask, time, flags and the hit's ids), so a
// forgotten one cannot silently make a ray miss.
#include <Eigen/Core>
#include <embree3/rtcore.h>

namespace sppnet::synth {

inline RTCRay embree_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tnear, float tfar) {
  RTCRay ray;
  ray.org_x = origin.x();
  ray.org_y = origin.y();
  ray.org_z = origin.z();
  ray.dir_x = direction.x();
  ray.dir_y = direction.y();
  ray.dir_z = direction.z();
  ray.tnear = tnear;
  ray.tfar = tfar;
  ray.time = 0;
  ray.mask = ~0u;
  ray.id = 0;
  ray.flags = 0;
  return ray;
}

// A ray with an empty hit record, for rtcIntersect1.
inline RTCRayHit embree_ray_hit(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tnear,
                                float tfar) {
  RTCRayHit rh;
  rh.ray = embree_ray(origin, direction, tnear, tfar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace sppnet::synth
