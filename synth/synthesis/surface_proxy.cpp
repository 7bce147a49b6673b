#include "synth/synthesis/surface_proxy.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "synth/embree/embree_ray.h"
#include "synth/embree/embree_device.h"
#include "synth/core/parallel_for.h"

namespace sppnet::synth {

std::vector<Disc> build_discs(const Map& map, const PointIndex& index, const OcclusionOptions& o) {
  std::vector<Disc> discs(map.points.size());
  // Neighbourhoods are searched from a radius that usually holds k points: the cloud's mean spacing guess.
  parallel_for(map.points.size(), 0, [&](std::size_t i) {
    const MapPoint& p = map.points[i];
    const Eigen::Vector3f x = p.xyz.cast<float>();
    Disc& d = discs[i];
    d.centre = x;
    const std::vector<uint32_t> nb = index.nearest(x, o.neighbours, 0.05f, uint32_t(i));
    Eigen::Vector3f toward = Eigen::Vector3f::Zero();
    for (const Observation& ob : p.track) {
      if (ob.view < map.views.size()) toward += (map.views[ob.view].pose.c.cast<float>() - x).normalized();
    }
    if (nb.size() < 3) {  // too few neighbours for a plane: a disc facing the cameras, as wide as its spacing
      d.normal = toward.norm() > 0 ? Eigen::Vector3f(toward.normalized()) : Eigen::Vector3f::UnitZ();
      d.radius = nb.empty() ? 0.f : float(o.radius_factor) * (index.point(nb[0]) - x).norm();
      return;
    }
    Eigen::Vector3f mean = x;
    for (uint32_t j : nb) mean += index.point(j);
    mean /= float(nb.size() + 1);
    Eigen::Matrix3f scatter = (x - mean) * (x - mean).transpose();
    float spacing = 0;
    for (uint32_t j : nb) {
      const Eigen::Vector3f dj = index.point(j) - mean;
      scatter += dj * dj.transpose();
      spacing += (index.point(j) - x).norm();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(scatter);
    Eigen::Vector3f n = eig.eigenvectors().col(0).normalized();
    if (n.dot(toward) < 0) n = -n;
    d.normal = n;
    d.radius = float(o.radius_factor) * spacing / float(nb.size());
  });
  return discs;
}

SurfaceProxy::SurfaceProxy(std::vector<Disc> discs) : discs_(std::move(discs)) {
  RTCDevice device = embree_device();
  scene_ = rtcNewScene(device);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  if (!discs_.empty()) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                          4 * sizeof(float), discs_.size()));
    auto* n = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), discs_.size()));
    for (std::size_t i = 0; i < discs_.size(); ++i) {
      const Disc& d = discs_[i];
      v[4 * i + 0] = d.centre.x();
      v[4 * i + 1] = d.centre.y();
      v[4 * i + 2] = d.centre.z();
      v[4 * i + 3] = d.radius;
      n[3 * i + 0] = d.normal.x();
      n[3 * i + 1] = d.normal.y();
      n[3 * i + 2] = d.normal.z();
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(scene_);
  check_embree("building the surface proxy");
}

SurfaceProxy::~SurfaceProxy() {
  if (scene_) rtcReleaseScene(scene_);
}

namespace {

bool occluded(RTCScene scene, const Eigen::Vector3f& from, const Eigen::Vector3f& dir, float tfar) {
  if (!(tfar > 0)) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray = embree_ray(from, dir, 0, tfar);
  rtcOccluded1(scene, &ctx, &ray);
  return ray.tfar < 0;  // Embree marks an occluded ray with tfar = −inf
}

}  // namespace

bool SurfaceProxy::blocked(const Eigen::Vector3f& from, uint32_t point) const {
  const Disc& d = discs_[point];
  const Eigen::Vector3f seg = d.centre - from;
  const float len = seg.norm();
  if (len <= 0) return false;
  return occluded(scene_, from, seg / len, len - 2.f * d.radius);
}

bool SurfaceProxy::blocked_segment(const Eigen::Vector3f& from, const Eigen::Vector3f& to) const {
  const Eigen::Vector3f seg = to - from;
  const float len = seg.norm();
  return len > 0 && occluded(scene_, from, seg / len, len);
}

bool SurfaceProxy::inside(const Eigen::Vector3f& centre, uint32_t rays, double back_fraction) const {
  uint32_t hits = 0, back = 0;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (uint32_t i = 0; i < rays; ++i) {
    // A Fibonacci sphere: evenly spread, the same directions for every candidate.
    const double z = 1.0 - 2.0 * (i + 0.5) / rays, r = std::sqrt(1 - z * z), phi = golden * i;
    const Eigen::Vector3f dir(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = embree_ray_hit(centre, dir, 0, std::numeric_limits<float>::infinity());
    rtcIntersect1(scene_, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    ++hits;
    // The disc's own normal (Embree's Ng may be flipped toward the ray for discs): back face when it faces away.
    back += discs_[rh.hit.primID].normal.dot(dir) > 0;
  }
  return hits * 4 >= rays && double(back) > back_fraction * double(hits);
}

}  // namespace sppnet::synth
