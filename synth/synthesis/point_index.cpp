#include "synth/synthesis/point_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "synth/embree/embree_device.h"

namespace sppnet::synth {

namespace {

void point_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* pts = static_cast<const Eigen::Vector3f*>(args->geometryUserPtr);
  const Eigen::Vector3f& p = pts[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = b->upper_x = p.x();
  b->lower_y = b->upper_y = p.y();
  b->lower_z = b->upper_z = p.z();
}

struct Query {
  const std::vector<Eigen::Vector3f>* points;
  const std::function<bool(uint32_t)>* visit;
  bool stopped = false;
};

bool visit_point(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<Query*>(args->userPtr);
  if (q->stopped) return false;
  const Eigen::Vector3f c(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f& p = (*q->points)[args->primID];
  if ((p - c).squaredNorm() <= args->query->radius * args->query->radius) {
    if (!(*q->visit)(args->primID)) {
      q->stopped = true;
      args->query->radius = 0;  // shrinking the radius ends the traversal soon
      return true;
    }
  }
  return false;
}

}  // namespace

PointIndex::PointIndex(std::vector<Eigen::Vector3f> points) : points_(std::move(points)) {
  RTCDevice device = embree_device();
  scene_ = rtcNewScene(device);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(points_.size()));
  rtcSetGeometryUserData(g, points_.data());
  rtcSetGeometryBoundsFunction(g, point_bounds, points_.data());
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene_);
  check_embree("building the point index");
}

PointIndex::~PointIndex() {
  if (scene_) rtcReleaseScene(scene_);
}

void PointIndex::for_each_within(const Eigen::Vector3f& centre, float radius,
                                 const std::function<bool(uint32_t)>& visit) const {
  if (points_.empty()) return;
  RTCPointQuery pq;
  pq.x = centre.x();
  pq.y = centre.y();
  pq.z = centre.z();
  pq.time = 0;
  pq.radius = radius;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  Query q{&points_, &visit};
  rtcPointQuery(scene_, &pq, &ctx, visit_point, &q);
}

std::vector<uint32_t> PointIndex::nearest(const Eigen::Vector3f& centre, uint32_t k, float start_radius,
                                          uint32_t exclude) const {
  const std::size_t available = points_.size() - (exclude < points_.size() ? 1 : 0);
  const std::size_t want = std::min<std::size_t>(k, available);
  std::vector<uint32_t> found;
  if (want == 0) return found;
  float radius = start_radius > 0 ? start_radius : 1e-3f;
  for (;;) {
    found.clear();
    for_each_within(centre, radius, [&](uint32_t i) {
      if (i != exclude) found.push_back(i);
      return true;
    });
    if (found.size() >= want || !std::isfinite(radius)) break;
    radius *= 2;
    if (radius > std::numeric_limits<float>::max() / 4) radius = std::numeric_limits<float>::infinity();
  }
  auto dist = [&](uint32_t i) { return (points_[i] - centre).squaredNorm(); };
  std::sort(found.begin(), found.end(), [&](uint32_t a, uint32_t b) {
    const float da = dist(a), db = dist(b);
    return da != db ? da < db : a < b;
  });
  found.resize(std::min(found.size(), want));
  return found;
}

}  // namespace sppnet::synth
