#pragma once
// Synthetic views for network tests: random keypoints (position, scale, orientation, descriptor) in a 640×480
// image and random poses; seeded, so a failure reproduces.
#include <random>
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::test {

inline std::vector<synth::View> random_views(int count, uint32_t seed, int keypoints = 200) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0, 640), y(0, 480), u(-1, 1), angle(-3.14159, 3.14159);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<synth::View> views(count);
  for (int i = 0; i < count; ++i) {
    synth::View& v = views[i];
    v.name = "view" + std::to_string(i);
    v.intrinsics = {640, 480, 500, 500, 320, 240, 0, 0};
    v.pose.c = Eigen::Vector3d(2 * u(rng), 2 * u(rng), u(rng));
    v.pose.q = Eigen::Quaterniond(1 + u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)).normalized();
    v.train = true;
    v.keypoints.resize(size_t(keypoints));
    for (synth::Keypoint& k : v.keypoints) {
      k.x = x(rng);
      k.y = y(rng);
      k.scale = 1 + 3 * (u(rng) + 1);
      k.orientation = angle(rng);
      for (auto& d : k.descriptor) d = static_cast<uint8_t>(byte(rng));
    }
  }
  return views;
}

}  // namespace sppnet::test
