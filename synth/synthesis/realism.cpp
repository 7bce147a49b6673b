#include "synth/synthesis/realism.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include <opencv2/calib3d.hpp>

namespace sppnet::synth {

std::vector<std::vector<uint32_t>> unmatched_keypoints(const Map& map) {
  std::vector<std::vector<bool>> used(map.views.size());
  for (std::size_t v = 0; v < map.views.size(); ++v) used[v].assign(map.views[v].keypoints.size(), false);
  for (const MapPoint& p : map.points)
    for (const Observation& o : p.track) used[o.view][o.keypoint] = true;
  std::vector<std::vector<uint32_t>> out(map.views.size());
  for (std::size_t v = 0; v < map.views.size(); ++v)
    for (uint32_t k = 0; k < used[v].size(); ++k)
      if (!used[v][k]) out[v].push_back(k);
  return out;
}

double outlier_fraction_of_training(const Map& map) {
  std::size_t tracked = 0, keypoints = 0;
  for (const MapPoint& p : map.points) tracked += p.track.size();
  for (const View& v : map.views) keypoints += v.keypoints.size();
  if (tracked == 0 || keypoints < tracked) return 0.0;
  return 0.5 * double(keypoints - tracked) / double(tracked);
}

double outlier_fraction_for(const RealismOptions& o, const Map& map) {
  return o.outlier_fraction_from_training ? outlier_fraction_of_training(map) : o.outlier_fraction;
}

namespace {

bool inside(const Intrinsics& K, double x, double y) { return x >= 0 && x < K.width && y >= 0 && y < K.height; }

}  // namespace

void add_pixel_noise(std::vector<SynthKeypoint>& kps, const Intrinsics& K, double sigma, SynthRandom& rng) {
  std::size_t kept = 0;
  for (SynthKeypoint& k : kps) {
    const double x = k.x + sigma * rng.normal(), y = k.y + sigma * rng.normal();
    if (!inside(K, x, y)) continue;
    k.x = float(x);
    k.y = float(y);
    kps[kept++] = k;
  }
  kps.resize(kept);
}

std::vector<KeypointRef> keypoint_pool(const std::vector<std::vector<uint32_t>>& unmatched) {
  std::vector<KeypointRef> pool;
  for (uint32_t v = 0; v < unmatched.size(); ++v)
    for (uint32_t k : unmatched[v]) pool.push_back({v, k});
  return pool;
}

namespace {

// A uniformly random keypoint of the pool, or a random observation of a uniformly random map point.
KeypointRef random_keypoint(const Map& map, std::span<const KeypointRef> pool, SynthRandom& rng) {
  if (!pool.empty()) return pool[rng.below(uint32_t(pool.size()))];
  const MapPoint& p = map.points[rng.below(uint32_t(map.points.size()))];
  const Observation& o = p.track[rng.below(uint32_t(p.track.size()))];
  return {o.view, o.keypoint};
}

// An outlier at uniformly random pixels of [x0, x1) × [y0, y1) copying keypoint `from`.
SynthKeypoint outlier_in(const Map& map, KeypointRef from, double x0, double x1, double y0, double y1,
                         const Intrinsics& K, SynthRandom& rng) {
  const Keypoint& src = map.views[from.view].keypoints[from.keypoint];
  SynthKeypoint k;
  k.set_copied(SynthKeypointKind::outlier, from);
  k.x = float(rng.uniform(x0, x1));
  k.y = float(rng.uniform(y0, y1));
  // Float rounding up to the border.
  if (!(k.x < K.width)) k.x = std::nextafter(float(K.width), 0.f);
  if (!(k.y < K.height)) k.y = std::nextafter(float(K.height), 0.f);
  k.scale = float(src.scale);
  k.orientation = float(src.orientation);
  return k;
}

}  // namespace

void add_random_outliers(std::vector<SynthKeypoint>& kps, uint32_t count, const Intrinsics& K, const Map& map,
                         SynthRandom& rng, std::span<const KeypointRef> pool) {
  if (map.points.empty()) return;
  for (uint32_t i = 0; i < count; ++i) {
    const KeypointRef from = random_keypoint(map, pool, rng);
    kps.push_back(outlier_in(map, from, 0, K.width, 0, K.height, K, rng));
  }
}

uint32_t add_uncovered_keypoints(std::vector<SynthKeypoint>& kps, const std::vector<VisiblePoint>& projected,
                                 uint32_t grid, const Intrinsics& K, const Map& map, SynthRandom& rng,
                                 std::span<const KeypointRef> pool, bool at_pool_keypoints) {
  if (map.points.empty() || grid == 0 || projected.empty()) return 0;
  const std::vector<uint32_t> count = points_per_cell(projected, K, grid);
  const auto covered = uint32_t(std::count_if(count.begin(), count.end(), [](uint32_t n) { return n > 0; }));
  const uint32_t per_cell = std::max<uint32_t>(1, uint32_t(std::lround(double(projected.size()) / covered)));
  const double w = double(K.width) / grid, h = double(K.height) / grid;
  // A pool keypoint's pixel in its own image, scaled to K's size.
  const auto pixel_of = [&](const KeypointRef& r) {
    const View& v = map.views[r.view];
    const Keypoint& k = v.keypoints[r.keypoint];
    return std::pair<double, double>{k.x * K.width / v.intrinsics.width, k.y * K.height / v.intrinsics.height};
  };
  // With at_pool_keypoints, the pool's keypoints by the cell they lie in.
  std::vector<std::vector<KeypointRef>> in_cell;
  if (at_pool_keypoints) {
    in_cell.resize(count.size());
    for (const KeypointRef& r : pool) {
      const auto [x, y] = pixel_of(r);
      if (!inside(K, x, y)) continue;
      in_cell[std::min(grid - 1, uint32_t(y / h)) * grid + std::min(grid - 1, uint32_t(x / w))].push_back(r);
    }
  }
  uint32_t added = 0;
  for (uint32_t c = 0; c < count.size(); ++c) {
    if (count[c]) continue;
    const double x0 = (c % grid) * w, y0 = (c / grid) * h;
    if (!at_pool_keypoints) {
      for (uint32_t i = 0; i < per_cell; ++i, ++added)
        kps.push_back(outlier_in(map, random_keypoint(map, pool, rng), x0, x0 + w, y0, y0 + h, K, rng));
      continue;
    }
    // Where the copied image found features in this cell, as many as it found (up to the covered cells' mean),
    // each at its own position: a blank surface stays blank.
    const std::vector<KeypointRef>& here = in_cell[c];
    for (uint32_t i = 0; i < std::min<std::size_t>(per_cell, here.size()); ++i, ++added) {
      const KeypointRef r = here[rng.below(uint32_t(here.size()))];
      const auto [x, y] = pixel_of(r);
      kps.push_back(outlier_in(map, r, x, x, y, y, K, rng));
    }
  }
  return added;
}

uint32_t add_homography_keypoints(std::vector<SynthKeypoint>& kps, const std::vector<VisiblePoint>& projected,
                                  uint32_t source, const std::vector<uint32_t>& source_unmatched, uint32_t count,
                                  const Intrinsics& K, const Map& map, uint32_t min_inliers, SynthRandom& rng,
                                  bool transfer_orientation) {
  if (count == 0 || source_unmatched.empty()) return 0;
  const View& src = map.views[source];
  std::vector<cv::Point2f> from, to;
  for (const VisiblePoint& v : projected) {
    for (const Observation& o : map.points[v.point].track) {
      if (o.view != source) continue;
      const Keypoint& k = src.keypoints[o.keypoint];
      from.emplace_back(float(k.x), float(k.y));
      to.emplace_back(v.x, v.y);
      break;
    }
  }
  if (from.size() < min_inliers || from.size() < 4) return 0;
  cv::Mat mask;
  // OpenCV's homography RANSAC seeds its own generator per call, so the fit depends only on the points.
  const cv::Mat H = cv::findHomography(from, to, cv::RANSAC, 3.0, mask, 2000, 0.995);
  if (H.empty() || cv::countNonZero(mask) < int(min_inliers)) return 0;
  const Eigen::Matrix3d h = [&] {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = H.at<double>(r, c);
    return m;
  }();
  // Draw `count` distinct unmatched keypoints: a partial Fisher–Yates over their indices.
  std::vector<uint32_t> pool = source_unmatched;
  const uint32_t n = std::min<uint32_t>(count, uint32_t(pool.size()));
  uint32_t added = 0;
  for (uint32_t i = 0; i < n; ++i) {
    std::swap(pool[i], pool[i + rng.below(uint32_t(pool.size()) - i)]);
    const Keypoint& k = src.keypoints[pool[i]];
    const Eigen::Vector3d p = h * Eigen::Vector3d(k.x, k.y, 1.0);
    if (!(p.z() > 1e-12)) continue;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    if (!inside(K, x, y)) continue;
    // The Jacobian of (x, y) = (p.x, p.y) / p.z at the keypoint: its determinant is the local area scale.
    Eigen::Matrix2d J;
    for (int c = 0; c < 2; ++c) {
      J(0, c) = (h(0, c) - x * h(2, c)) / p.z();
      J(1, c) = (h(1, c) - y * h(2, c)) / p.z();
    }
    SynthKeypoint s;
    s.set_copied(SynthKeypointKind::homography, {source, pool[i]});
    s.x = float(x);
    s.y = float(y);
    s.scale = float(k.scale * std::sqrt(std::abs(J.determinant())));
    const Eigen::Vector2d turned = J * Eigen::Vector2d(std::cos(k.orientation), std::sin(k.orientation));
    s.orientation = transfer_orientation ? float(std::atan2(turned.y(), turned.x())) : float(k.orientation);
    kps.push_back(s);
    ++added;
  }
  return added;
}

}  // namespace sppnet::synth
