#include "synth/synthesis/map_visibility.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "synth/synthesis/random.h"

namespace sppnet::synth {

namespace {

double focal(const Intrinsics& K) { return 0.5 * (K.fx + K.fy); }

// The world direction that image j's pixel direction (cos θ, sin θ) stands for on the plane through the point
// parallel to that image: a pixel step (du, dv) there is the camera step (du / fx, dv / fy, 0) times the depth.
Eigen::Vector3f orientation_direction(const View& v, double orientation) {
  const Eigen::Vector3d in_camera(std::cos(orientation) / v.intrinsics.fx, std::sin(orientation) / v.intrinsics.fy, 0);
  return (v.pose.rotation().transpose() * in_camera).normalized().cast<float>();
}

// The image direction, as an orientation, of the world direction `along` at camera point Xc (z > 0): the
// derivative of the pinhole projection (fx x / z + cx, fy y / z + cy) along R·along, less its positive 1/z².
float projected_orientation(const Intrinsics& K, const Eigen::Matrix3f& R, const Eigen::Vector3f& Xc,
                            const Eigen::Vector3f& along) {
  const Eigen::Vector3f d = R * along;
  const float du = float(K.fx) * (d.x() * Xc.z() - Xc.x() * d.z());
  const float dv = float(K.fy) * (d.y() * Xc.z() - Xc.y() * d.z());
  return std::atan2(dv, du);
}

// Aim for buckets of about this many points: few enough to cull finely, many enough that culling stays cheap.
constexpr double kPointsPerBucket = 64;

}  // namespace

MapVisibility::MapVisibility(const Map& map, const SelectionOptions& options) : map_(map), opt_(options) {
  obs_begin_.reserve(map.points.size() + 1);
  obs_begin_.push_back(0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const MapPoint& p : map.points) {
    lo = lo.cwiseMin(p.xyz);
    hi = hi.cwiseMax(p.xyz);
    for (uint32_t t = 0; t < p.track.size(); ++t) {
      const Observation& ob = p.track[t];
      const View& v = map.views[ob.view];
      const Keypoint& k = v.keypoints[ob.keypoint];
      const double z = v.pose.to_camera(p.xyz).z();
      if (!(z > 0) || !(k.scale > 0)) continue;  // behind its own camera, or no SIFT scale: no usable evidence
      Obs o;
      o.centre = v.pose.c.cast<float>();
      o.dir = (v.pose.c - p.xyz).normalized().cast<float>();
      o.scale_depth = float(k.scale * z / focal(v.intrinsics));
      o.orientation = float(k.orientation);
      o.along = orientation_direction(v, k.orientation);
      o.track_index = t;
      obs_.push_back(o);
    }
    obs_begin_.push_back(uint32_t(obs_.size()));
  }
  if (map.points.empty()) return;
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-6);
  const double volume = extent.prod();
  const double cell = std::max(std::cbrt(volume / std::max(1.0, map.points.size() / kPointsPerBucket)),
                               extent.maxCoeff() * 1e-4);
  std::unordered_map<uint64_t, uint32_t> index;
  for (uint32_t i = 0; i < map.points.size(); ++i) {
    const Eigen::Vector3d c = ((map.points[i].xyz - lo) / cell).array().floor();
    const uint64_t key = (uint64_t(c.x()) << 42) ^ (uint64_t(c.y()) << 21) ^ uint64_t(c.z());
    auto [it, fresh] = index.emplace(key, uint32_t(buckets_.size()));
    if (fresh) {
      Bucket b;
      b.lo = Eigen::Vector3f::Constant(INFINITY);
      b.hi = -b.lo;
      buckets_.push_back(b);
    }
    Bucket& b = buckets_[it->second];
    b.points.push_back(i);
    const Eigen::Vector3f x = map.points[i].xyz.cast<float>();
    b.lo = b.lo.cwiseMin(x);
    b.hi = b.hi.cwiseMax(x);
    for (uint32_t o = obs_begin_[i]; o < obs_begin_[i + 1]; ++o) b.max_scale_depth = std::max(b.max_scale_depth, obs_[o].scale_depth);
  }
}

bool MapVisibility::in_frustum(const Intrinsics& K, const Pose& pose, const Eigen::Vector3d& X) {
  const std::optional<Eigen::Vector2d> px = project(K, pose, X);
  return px && px->x() >= 0 && px->x() < K.width && px->y() >= 0 && px->y() < K.height;
}

std::vector<VisiblePoint> MapVisibility::visible(const Intrinsics& K, const Pose& pose,
                                                 const std::function<bool(uint32_t)>& occluded, uint64_t seed) const {
  std::vector<VisiblePoint> out;
  const Eigen::Matrix3f R = pose.rotation().cast<float>();
  const Eigen::Vector3f t = pose.translation().cast<float>();
  const Eigen::Vector3f c = pose.c.cast<float>();
  const float f = float(focal(K));
  // Frustum planes through the centre, in camera coordinates, widened by 10 % against lens distortion.
  const float W = float(K.width), H = float(K.height), m = 0.1f * std::max(W, H);
  const Eigen::Vector3f planes[5] = {{float(K.fx), 0, float(K.cx) + m},
                                     {-float(K.fx), 0, W - float(K.cx) + m},
                                     {0, float(K.fy), float(K.cy) + m},
                                     {0, -float(K.fy), H - float(K.cy) + m},
                                     {0, 0, 1}};
  const float cos_max = float(std::cos(opt_.max_angle_deg * M_PI / 180.0));
  const float min_scale = float(opt_.min_scale_px), max_scale = float(opt_.max_scale_px);
  for (const Bucket& b : buckets_) {
    Eigen::Vector3f corner[8];
    float zmin = INFINITY;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f w((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(), (k & 4) ? b.hi.z() : b.lo.z());
      corner[k] = R * w + t;
      zmin = std::min(zmin, corner[k].z());
    }
    if (zmin > b.max_scale_depth * f / min_scale) continue;  // every point too far to keep a scale ≥ min_scale
    bool culled = false;
    for (const Eigen::Vector3f& pl : planes) {
      bool all_out = true;
      for (const Eigen::Vector3f& q : corner) all_out = all_out && pl.dot(q) < 0;
      if (all_out) {
        culled = true;
        break;
      }
    }
    if (culled) continue;
    for (uint32_t i : b.points) {
      const MapPoint& p = map_.points[i];
      const Eigen::Vector3f X = p.xyz.cast<float>();
      const Eigen::Vector3f Xc = R * X + t;
      const float z = Xc.z();
      if (!(z > 0)) continue;
      const std::optional<Eigen::Vector2d> px = project(K, pose, p.xyz);
      if (!px || !(px->x() >= 0 && px->x() < K.width && px->y() >= 0 && px->y() < K.height)) continue;
      const Eigen::Vector3f dir = (c - X).normalized();
      int best = -1;
      float best_d2 = INFINITY, best_scale = 0;
      // random_observation: a reservoir of one over the passing observations, its stream seeded only then.
      uint32_t passing = 0;
      SynthRandom pick(opt_.random_observation ? mix_seed(seed, i) : 0);
      for (uint32_t o = obs_begin_[i]; o < obs_begin_[i + 1]; ++o) {
        const Obs& ob = obs_[o];
        if (ob.dir.dot(dir) < cos_max) continue;
        const float s = ob.scale_depth * f / z;
        if (!(s >= min_scale && s <= max_scale)) continue;
        const float d2 = (ob.centre - c).squaredNorm();
        const bool take = opt_.random_observation ? pick.below(++passing) == 0 : d2 < best_d2;
        if (take) {
          best_d2 = d2;
          best = int(o);
          best_scale = s;
        }
      }
      if (best < 0) continue;
      if (occluded && occluded(i)) continue;
      VisiblePoint v;
      v.point = i;
      v.track_index = obs_[size_t(best)].track_index;
      v.x = float(px->x());
      v.y = float(px->y());
      v.scale = best_scale;
      v.orientation = opt_.transfer_orientation ? projected_orientation(K, R, Xc, obs_[size_t(best)].along)
                                                : obs_[size_t(best)].orientation;
      out.push_back(v);
    }
  }
  std::sort(out.begin(), out.end(), [](const VisiblePoint& a, const VisiblePoint& b) { return a.point < b.point; });
  return out;
}

std::vector<uint32_t> points_per_cell(const std::vector<VisiblePoint>& pts, const Intrinsics& K, uint32_t grid) {
  std::vector<uint32_t> count(std::size_t(grid) * grid, 0);
  for (const VisiblePoint& v : pts) {
    const uint32_t cx = std::min(grid - 1, uint32_t(v.x * grid / K.width));
    const uint32_t cy = std::min(grid - 1, uint32_t(v.y * grid / K.height));
    ++count[std::size_t(cy) * grid + cx];
  }
  return count;
}

}  // namespace sppnet::synth
