#pragma once
// Hand-built maps for the synthesis tests: points on known surfaces, seen by training cameras at known poses, so
// every criterion's answer is known in advance.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/synthesis_options.h"

namespace sppnet::test {

inline synth::Intrinsics test_camera() {
  return {.width = 640, .height = 480, .fx = 500, .fy = 500, .cx = 320, .cy = 240};
}

// A camera at `c` looking along +z with x right, y down (world = camera axes), turned by `yaw_deg` about y.
inline synth::Pose camera_at(const Eigen::Vector3d& c, double yaw_deg = 0) {
  synth::Pose p;
  p.c = c;
  // World→camera rotation: the inverse of the camera's turn about the world y axis.
  p.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())).conjugate();
  return p;
}

class MapBuilder {
 public:
  explicit MapBuilder(uint64_t seed = 7) : rng_(seed) {}

  uint32_t add_camera(const synth::Pose& pose) {
    synth::View v;
    v.name = "train/" + std::to_string(map.views.size());
    v.intrinsics = test_camera();
    v.pose = pose;
    v.train = true;
    map.views.push_back(v);
    return uint32_t(map.views.size() - 1);
  }

  // A point observed by every camera that sees it inside its image (or by `only` when given), with a
  // per-point random descriptor, ±`jitter` per observation, and SIFT scale `scale` px.
  uint32_t add_point(const Eigen::Vector3d& X, double scale = 4.0, int jitter = 3, std::vector<uint32_t> only = {}) {
    synth::MapPoint p;
    p.xyz = X;
    std::array<uint8_t, 128> base;
    for (auto& b : base) b = uint8_t(20 + rng_() % 200);
    if (only.empty())
      for (uint32_t v = 0; v < map.views.size(); ++v) only.push_back(v);
    for (uint32_t v : only) {
      synth::View& view = map.views[v];
      const auto px = synth::project(view.intrinsics, view.pose, X);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= view.intrinsics.width || px->y() >= view.intrinsics.height)
        continue;
      synth::Keypoint k;
      k.x = px->x();
      k.y = px->y();
      k.scale = scale;
      k.orientation = 0.5;
      for (int c = 0; c < 128; ++c) k.descriptor[c] = uint8_t(std::clamp<int>(base[c] + int(rng_() % (2 * jitter + 1)) - jitter, 0, 255));
      p.track.push_back({v, uint32_t(view.keypoints.size())});
      view.keypoints.push_back(k);
    }
    if (p.track.size() < 1) return UINT32_MAX;
    map.points.push_back(p);
    return uint32_t(map.points.size() - 1);
  }

  // Points on the rectangle z = depth, x ∈ [x0, x1], y ∈ [y0, y1], every `step`.
  void add_wall(double depth, double x0, double x1, double y0, double y1, double step, double scale = 4.0) {
    for (double y = y0; y <= y1 + 1e-9; y += step)
      for (double x = x0; x <= x1 + 1e-9; x += step) add_point({x, y, depth}, scale);
  }

  synth::Map map;

 private:
  std::mt19937_64 rng_;
};

inline synth::Candidate candidate_at(const synth::Pose& pose, uint32_t source = 0, uint64_t seed = 11) {
  synth::Candidate c;
  c.source = source;
  c.pose = pose;
  c.seed = seed;
  return c;
}

}  // namespace sppnet::test

namespace sppnet::test {

// A camera at `c` looking at `target`, with `up` pointing up in its image (image rows grow downwards).
inline synth::Pose look_at(const Eigen::Vector3d& c, const Eigen::Vector3d& target,
                           Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0)) {
  const Eigen::Vector3d z = (target - c).normalized();
  if (std::abs(z.dot(up.normalized())) > 0.99) up = Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d y = (-up + up.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d Rcw;  // camera→world: columns are the camera axes
  Rcw.col(0) = x;
  Rcw.col(1) = y;
  Rcw.col(2) = z;
  synth::Pose p;
  p.c = c;
  p.q = Eigen::Quaterniond(Rcw.transpose()).normalized();
  return p;
}

// Two walls seen by a short trajectory of cameras: enough for every step of the synthesizer to act.
inline synth::Map corridor() {
  MapBuilder b;
  for (int i = 0; i < 6; ++i) b.add_camera(camera_at({0.4 * i, 0, 0}, 10 * (i % 3) - 10));
  b.add_wall(6, -3, 5, -2, 2, 0.15);
  b.add_wall(3, 1, 2, -0.5, 0.5, 0.08);
  // Some unmatched keypoints in each view, for the homography step.
  for (synth::View& v : b.map.views)
    for (int k = 0; k < 40; ++k) {
      synth::Keypoint kp;
      kp.x = 10 + 15 * k;
      kp.y = 30 + 10 * k;
      kp.scale = 2.5;
      v.keypoints.push_back(kp);
    }
  return b.map;
}

// No noise and no outliers, one thread: every number of a view is known.
inline synth::SynthesisOptions exact_options() {
  synth::SynthesisOptions o;
  o.realism.descriptor_noise = o.realism.pixel_noise = o.realism.outliers = false;
  o.threads = 1;
  return o;
}

inline synth::SynthesisOptions small_run(unsigned threads) {
  synth::SynthesisOptions o;
  o.augmentation.per_pose = 12;
  o.threads = threads;
  o.seed = 5;
  return o;
}

}  // namespace sppnet::test
