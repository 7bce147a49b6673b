#pragma once
// A small synthetic SfM map whose answers are known, for the geometric baseline's tests (unit and CLI): map points
// with SIFT-like descriptors, seen by two training views, and test views that see them from known poses (distorted
// pixels, sub-pixel noise, clutter and wrong matches among the keypoints).
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::test {

using Descriptor = std::array<uint8_t, 128>;

inline synth::Intrinsics camera() {
  return {.width = 640, .height = 480, .fx = 520, .fy = 510, .cx = 321.5, .cy = 238.25, .k1 = -0.08, .k2 = 0.02};
}

inline synth::Pose pose(double yaw_deg, double pitch_deg, const Eigen::Vector3d& c) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
  return synth::Pose::from_qc(q, c);
}

struct PnpScene {
  std::mt19937 rng{7};
  synth::Map map;
  std::vector<Descriptor> descriptors;  // per point

  Descriptor random_descriptor() {
    std::uniform_int_distribution<int> value(0, 120);
    Descriptor d;
    for (uint8_t& v : d) v = uint8_t(value(rng));
    return d;
  }
  // The point's descriptor as another image sees it: a little noise on every entry.
  Descriptor seen(const Descriptor& d) {
    std::uniform_int_distribution<int> noise(-3, 3);
    Descriptor out;
    for (std::size_t i = 0; i < d.size(); ++i) out[i] = uint8_t(std::clamp(int(d[i]) + noise(rng), 0, 255));
    return out;
  }
  synth::Keypoint keypoint(const Eigen::Vector2d& px, const Descriptor& d) {
    synth::Keypoint k;
    k.x = px.x();
    k.y = px.y();
    k.scale = 2;
    k.descriptor = d;
    return k;
  }

  // `points` points in a box 4–9 m in front of the origin, each seen by both training views.
  explicit PnpScene(int points) {
    std::uniform_real_distribution<double> xy(-2.5, 2.5), z(4, 9);
    map.views.resize(2);
    map.views[0].name = "train0.png";
    map.views[1].name = "train1.png";
    map.views[0].pose = pose(-5, 0, {-0.5, 0, 0});
    map.views[1].pose = pose(5, 2, {0.5, 0.1, 0});
    for (synth::View& v : map.views) {
      v.intrinsics = camera();
      v.train = true;
    }
    while (int(map.points.size()) < points) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      synth::MapPoint p;
      p.xyz = X;
      const Descriptor d = random_descriptor();
      for (uint32_t v = 0; v < 2; ++v) {
        const auto px = synth::project(camera(), map.views[v].pose, X);
        if (!px) throw std::logic_error("a map point behind a training camera");
        p.track.push_back({v, uint32_t(map.views[v].keypoints.size())});
        map.views[v].keypoints.push_back(keypoint(*px, seen(d)));
      }
      map.points.push_back(p);
      descriptors.push_back(d);
    }
  }

  // A test view at `truth` seeing every `stride`-th point (pixel noise σ = `noise_px`), plus clutter: keypoints
  // with descriptors of no point, and keypoints of real points at wrong places (matches RANSAC must reject).
  synth::View test_view(const synth::Pose& truth, int stride, double noise_px, int clutter, int wrong) {
    synth::View v;
    v.name = "test.png";
    v.intrinsics = camera();
    v.pose = truth;
    v.test = true;
    std::normal_distribution<double> noise(0, noise_px);
    std::uniform_real_distribution<double> u(0, 640), w(0, 480);
    for (std::size_t i = 0; i < map.points.size(); i += std::size_t(stride)) {
      const auto px = synth::project(camera(), truth, map.points[i].xyz);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() > 640 || px->y() > 480) continue;
      v.keypoints.push_back(keypoint(*px + Eigen::Vector2d(noise(rng), noise(rng)), seen(descriptors[i])));
    }
    for (int i = 0; i < clutter; ++i) v.keypoints.push_back(keypoint({u(rng), w(rng)}, random_descriptor()));
    for (int i = 0; i < wrong; ++i) {
      v.keypoints.push_back(keypoint({u(rng), w(rng)}, seen(descriptors[std::size_t(i * 7 + 1) % descriptors.size()])));
    }
    std::shuffle(v.keypoints.begin(), v.keypoints.end(), rng);
    return v;
  }
};

}  // namespace sppnet::test
