#include "synth/synthesis/surface_transfer.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Dense>

namespace sppnet::synth {
namespace {

constexpr uint32_t kNeighbours = 6;      // nearest tracked keypoints a plane is fitted to …
constexpr uint32_t kMinNeighbours = 4;   // … of which at least this many must agree with it
constexpr double kPlaneTolerance = 0.03;  // relative inverse-depth residual of a neighbour on the plane
constexpr double kDepthRange = 1.25;     // the keypoint's depth within [min / this, max · this] of its neighbours'

double focal(const Intrinsics& K) { return 0.5 * (K.fx + K.fy); }

// A keypoint of the view that a map point holds: its undistorted normalised pixel, inverse depth and 3-D point.
struct Tracked {
  Eigen::Vector2d u;
  double w = 0;
  Eigen::Vector3d X;
  float x = 0, y = 0;  // its pixel, for the neighbour search
};

// The tracked keypoints of one view bucketed on a square grid of `cell` pixels: the neighbours within `cell` of a
// pixel lie in the 3×3 buckets around it.
class PixelBuckets {
 public:
  PixelBuckets(const std::vector<Tracked>& t, const Intrinsics& K, double cell)
      : cell_(cell), nx_(int(std::ceil(K.width / cell)) + 1), ny_(int(std::ceil(K.height / cell)) + 1),
        first_(std::size_t(nx_) * ny_ + 1, 0) {
    std::vector<uint32_t> bucket(t.size());
    for (uint32_t i = 0; i < t.size(); ++i) bucket[i] = index(t[i].x, t[i].y), ++first_[bucket[i] + 1];
    std::partial_sum(first_.begin(), first_.end(), first_.begin());
    items_.resize(t.size());
    std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
    for (uint32_t i = 0; i < t.size(); ++i) items_[fill[bucket[i]]++] = i;
  }
  // The up to k nearest within `cell` of (x, y), nearest first.
  std::vector<uint32_t> nearest(const std::vector<Tracked>& t, double x, double y, uint32_t k) const {
    std::vector<std::pair<double, uint32_t>> found;
    const int bx = std::clamp(int(x / cell_), 0, nx_ - 1), by = std::clamp(int(y / cell_), 0, ny_ - 1);
    for (int j = std::max(0, by - 1); j <= std::min(ny_ - 1, by + 1); ++j)
      for (int i = std::max(0, bx - 1); i <= std::min(nx_ - 1, bx + 1); ++i) {
        const std::size_t b = std::size_t(j) * nx_ + i;
        for (uint32_t n = first_[b]; n < first_[b + 1]; ++n) {
          const Tracked& p = t[items_[n]];
          const double d2 = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y);
          if (d2 <= cell_ * cell_) found.push_back({d2, items_[n]});
        }
      }
    const std::size_t keep = std::min<std::size_t>(k, found.size());
    std::partial_sort(found.begin(), found.begin() + keep, found.end());
    std::vector<uint32_t> out;
    for (std::size_t i = 0; i < keep; ++i) out.push_back(found[i].second);
    return out;
  }

 private:
  uint32_t index(double x, double y) const {
    return uint32_t(std::clamp(int(y / cell_), 0, ny_ - 1) * nx_ + std::clamp(int(x / cell_), 0, nx_ - 1));
  }
  double cell_;
  int nx_, ny_;
  std::vector<uint32_t> first_, items_;
};

// Inverse depth as a·u + b·v + c over the neighbours `use` (least squares); false when they are collinear.
bool fit_plane(const std::vector<Tracked>& t, const std::vector<uint32_t>& use, Eigen::Vector3d& abc) {
  Eigen::MatrixXd A(use.size(), 3);
  Eigen::VectorXd w(use.size());
  for (std::size_t i = 0; i < use.size(); ++i) {
    A.row(i) << t[use[i]].u.x(), t[use[i]].u.y(), 1.0;
    w(i) = t[use[i]].w;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-9);
  if (qr.rank() < 3) return false;
  abc = qr.solve(w);
  return abc.allFinite();
}

}  // namespace

std::vector<std::vector<SurfacePoint>> surface_points(const Map& map,
                                                      const std::vector<std::vector<uint32_t>>& unmatched) {
  std::vector<std::vector<Tracked>> tracked(map.views.size());
  for (const MapPoint& p : map.points)
    for (const Observation& o : p.track) {
      const View& v = map.views[o.view];
      const Keypoint& k = v.keypoints[o.keypoint];
      const double z = v.pose.to_camera(p.xyz).z();
      if (!(z > 0)) continue;
      Tracked t;
      t.u = normalised_point(v.intrinsics, {k.x, k.y});
      t.w = 1.0 / z;
      t.X = p.xyz;
      t.x = float(k.x), t.y = float(k.y);
      tracked[o.view].push_back(t);
    }
  std::vector<std::vector<SurfacePoint>> out(map.views.size());
  for (std::size_t v = 0; v < map.views.size() && v < unmatched.size(); ++v) {
    const View& view = map.views[v];
    const std::vector<Tracked>& t = tracked[v];
    if (t.size() < kMinNeighbours) continue;
    const double cell = std::max(view.intrinsics.width, view.intrinsics.height) / 16.0;
    const PixelBuckets buckets(t, view.intrinsics, cell);
    const Eigen::Matrix3d Rt = view.pose.rotation().transpose();
    for (const uint32_t kp : unmatched[v]) {
      const Keypoint& k = view.keypoints[kp];
      std::vector<uint32_t> use = buckets.nearest(t, k.x, k.y, kNeighbours);
      Eigen::Vector3d abc;
      // Drop the neighbour furthest off the plane until every one left lies on it (or too few are left).
      bool planar = false;
      while (use.size() >= kMinNeighbours && fit_plane(t, use, abc)) {
        std::size_t worst = 0;
        double worst_r = -1;
        for (std::size_t i = 0; i < use.size(); ++i) {
          const Tracked& n = t[use[i]];
          const double r = std::abs(abc.dot(Eigen::Vector3d(n.u.x(), n.u.y(), 1.0)) - n.w) / n.w;
          if (r > worst_r) worst_r = r, worst = i;
        }
        if (worst_r <= kPlaneTolerance) {
          planar = true;
          break;
        }
        use.erase(use.begin() + std::ptrdiff_t(worst));
      }
      if (!planar) continue;
      const Eigen::Vector2d u = normalised_point(view.intrinsics, {k.x, k.y});
      const double w = abc.dot(Eigen::Vector3d(u.x(), u.y(), 1.0));
      double w_lo = INFINITY, w_hi = 0, spacing = 0;
      for (uint32_t i : use) w_lo = std::min(w_lo, t[i].w), w_hi = std::max(w_hi, t[i].w);
      if (!(w > 0) || w > w_hi * kDepthRange || w < w_lo / kDepthRange) continue;
      const double z = 1.0 / w;
      SurfacePoint s;
      s.keypoint = kp;
      const Eigen::Vector3d X = view.pose.c + Rt * (z * Eigen::Vector3d(u.x(), u.y(), 1.0));
      s.X = X.cast<float>();
      for (uint32_t i : use) spacing += (t[i].X - X).norm();
      s.margin = float(2.0 * spacing / double(use.size()));
      s.scale_depth = float(k.scale * z / focal(view.intrinsics));
      if (!(s.scale_depth > 0) || !s.X.allFinite()) continue;
      out[v].push_back(s);
    }
  }
  return out;
}

uint32_t add_surface_keypoints(std::vector<SynthKeypoint>& kps, std::span<const SurfacePoint> points, uint32_t source,
                               const Map& map, const Intrinsics& K, const Pose& pose, const SelectionOptions& selection,
                               uint32_t limit, SynthRandom& rng, const SegmentBlocked& blocked) {
  const View& src = map.views[source];
  const Eigen::Vector3f c_new = pose.c.cast<float>(), c_src = src.pose.c.cast<float>();
  const float cos_max = float(std::cos(selection.max_angle_deg * M_PI / 180.0)), f = float(focal(K));
  std::vector<SynthKeypoint> seen;
  for (const SurfacePoint& s : points) {
    const Eigen::Vector3d X = s.X.cast<double>();
    const double z = pose.to_camera(X).z();
    if (!(z > 0)) continue;
    const std::optional<Eigen::Vector2d> px = project(K, pose, X);
    if (!px || !(px->x() >= 0 && px->x() < K.width && px->y() >= 0 && px->y() < K.height)) continue;
    if ((c_src - s.X).normalized().dot((c_new - s.X).normalized()) < cos_max) continue;
    const float scale = s.scale_depth * f / float(z);
    if (!(scale >= selection.min_scale_px && scale <= selection.max_scale_px)) continue;
    if (blocked) {
      const Eigen::Vector3f to_camera = c_new - s.X;
      const float length = to_camera.norm();
      if (length > s.margin && blocked(c_new, s.X + to_camera * (s.margin / length))) continue;
    }
    SynthKeypoint k;
    k.set_copied(SynthKeypointKind::homography, {source, s.keypoint});
    k.x = float(px->x());
    k.y = float(px->y());
    k.scale = scale;
    k.orientation = float(src.keypoints[s.keypoint].orientation);
    seen.push_back(k);
  }
  const uint32_t n = limit ? std::min<uint32_t>(limit, uint32_t(seen.size())) : uint32_t(seen.size());
  for (uint32_t i = 0; i < n; ++i) {  // a partial Fisher–Yates: n of them at random
    if (limit) std::swap(seen[i], seen[i + rng.below(uint32_t(seen.size()) - i)]);
    kps.push_back(seen[i]);
  }
  return n;
}

}  // namespace sppnet::synth
