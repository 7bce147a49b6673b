#include "synth/render/raycaster.h"

#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

#include "synth/embree/embree_ray.h"

namespace sppnet::synth::render {

namespace {

[[noreturn]] void embree_failure(RTCDevice device, const char* what) {
  const RTCError e = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
  throw std::runtime_error(std::string("Embree: ") + what + " failed (error " + std::to_string(int(e)) + ")");
}

}  // namespace

RayCaster::RayCaster(const std::vector<Surface>& surfaces, int threads) {
  const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : "";
  device_ = rtcNewDevice(config.c_str());
  if (!device_) embree_failure(nullptr, "creating a device");
  scene_ = rtcNewScene(device_);
  if (!scene_) embree_failure(device_, "creating a scene");

  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), 4 * surfaces.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), 2 * surfaces.size()));
  if (!vertices || !indices) embree_failure(device_, "allocating the triangles");
  // Surface i is triangles 2i and 2i+1, so a hit's primitive id names its surface.
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const Surface& s = surfaces[i];
    const Eigen::Vector3d corners[4] = {s.corner, s.corner + s.u, s.corner + s.u + s.v, s.corner + s.v};
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < 3; ++c) vertices[12 * i + 3 * k + c] = float(corners[k][c]);
    }
    const unsigned b = unsigned(4 * i);
    const unsigned tri[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
    for (int k = 0; k < 6; ++k) indices[6 * i + k] = tri[k];
  }
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);  // spatial splits: the ground is two huge triangles
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) embree_failure(device_, "building the BVH");
}

RayCaster::~RayCaster() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

std::optional<RayHit> RayCaster::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                           float near, float far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = embree_ray_hit(origin, direction, near, far);
  rtcIntersect1(scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return RayHit{int(rh.hit.primID / 2), rh.ray.tfar};
}

namespace {

// Embree's packet types and calls by width, so one body serves 4- and 8-wide packets.
template <int N>
struct Packet;
template <>
struct Packet<4> {
  using RayHit = RTCRayHit4;
  using Ray = RTCRay4;
  static void intersect(const int* v, RTCScene s, RTCIntersectContext* c, RayHit* r) { rtcIntersect4(v, s, c, r); }
  static void occluded(const int* v, RTCScene s, RTCIntersectContext* c, Ray* r) { rtcOccluded4(v, s, c, r); }
};
template <>
struct Packet<8> {
  using RayHit = RTCRayHit8;
  using Ray = RTCRay8;
  static void intersect(const int* v, RTCScene s, RTCIntersectContext* c, RayHit* r) { rtcIntersect8(v, s, c, r); }
  static void occluded(const int* v, RTCScene s, RTCIntersectContext* c, Ray* r) { rtcOccluded8(v, s, c, r); }
};

template <int N, typename R>
void fill_rays(R& ray, const Eigen::Vector3f* origin, const Eigen::Vector3f* direction, const float* far) {
  for (int i = 0; i < N; ++i) {
    ray.org_x[i] = origin[i].x();
    ray.org_y[i] = origin[i].y();
    ray.org_z[i] = origin[i].z();
    ray.dir_x[i] = direction[i].x();
    ray.dir_y[i] = direction[i].y();
    ray.dir_z[i] = direction[i].z();
    ray.tnear[i] = 0;
    ray.tfar[i] = far ? far[i] : std::numeric_limits<float>::infinity();
    ray.time[i] = 0;
    ray.mask[i] = ~0u;
    ray.id[i] = unsigned(i);
    ray.flags[i] = 0;
  }
}

RTCIntersectContext coherent_context() {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring pixels' samples
  return context;
}

template <int N>
void intersect_packet(RTCScene scene, const Eigen::Vector3f* origin, const Eigen::Vector3f* direction,
                      const bool* valid, std::optional<RayHit>* hits) {
  RTCIntersectContext context = coherent_context();
  alignas(32) typename Packet<N>::RayHit rh;
  alignas(32) int mask[N];
  fill_rays<N>(rh.ray, origin, direction, nullptr);
  for (int i = 0; i < N; ++i) {
    mask[i] = valid[i] ? -1 : 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  Packet<N>::intersect(mask, scene, &context, &rh);
  for (int i = 0; i < N; ++i) {
    if (valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
      hits[i] = RayHit{int(rh.hit.primID[i] / 2), rh.ray.tfar[i]};
    } else {
      hits[i].reset();
    }
  }
}

template <int N>
void occluded_packet(RTCScene scene, const Eigen::Vector3f* origin, const Eigen::Vector3f* direction, const float* far,
                     const bool* valid, bool* occluded) {
  RTCIntersectContext context = coherent_context();
  alignas(32) typename Packet<N>::Ray ray;
  alignas(32) int mask[N];
  fill_rays<N>(ray, origin, direction, far);
  for (int i = 0; i < N; ++i) mask[i] = valid[i] ? -1 : 0;
  Packet<N>::occluded(mask, scene, &context, &ray);
  for (int i = 0; i < N; ++i) occluded[i] = valid[i] && ray.tfar[i] < 0;  // −inf on any hit
}

}  // namespace

void RayCaster::intersect4(const Eigen::Vector3f origin[4], const Eigen::Vector3f direction[4], const bool valid[4],
                           std::optional<RayHit> hits[4]) const {
  intersect_packet<4>(scene_, origin, direction, valid, hits);
}

void RayCaster::occluded4(const Eigen::Vector3f origin[4], const Eigen::Vector3f direction[4], const float far[4],
                          const bool valid[4], bool occluded[4]) const {
  occluded_packet<4>(scene_, origin, direction, far, valid, occluded);
}

void RayCaster::intersect8(const Eigen::Vector3f origin[8], const Eigen::Vector3f direction[8], const bool valid[8],
                           std::optional<RayHit> hits[8]) const {
  intersect_packet<8>(scene_, origin, direction, valid, hits);
}

void RayCaster::occluded8(const Eigen::Vector3f origin[8], const Eigen::Vector3f direction[8], const float far[8],
                          const bool valid[8], bool occluded[8]) const {
  occluded_packet<8>(scene_, origin, direction, far, valid, occluded);
}

bool RayCaster::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near,
                         float far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = embree_ray(origin, direction, near, far);
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0;  // Embree sets tfar to −inf on any hit
}

}  // namespace sppnet::synth::render
