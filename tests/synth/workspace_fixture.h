#pragma once
// Small maps and views with every field set to something non-trivial, for store and workspace tests.
#include <random>

#include "synth/core/scene.h"

namespace sppnet::test {

inline synth::View random_view(std::mt19937& rng, const std::string& name, int keypoints) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> byte(0, 255);
  synth::View v;
  v.name = name;
  v.intrinsics = {640, 480, 500 + u(rng), 501 + u(rng), 320.25, 239.75, 1e-3 * u(rng), 1e-5 * u(rng)};
  v.pose.q = Eigen::Quaterniond(1, 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)).normalized();
  v.pose.c = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10;
  for (int i = 0; i < keypoints; ++i) {
    synth::Keypoint k;
    k.x = 320 + 300 * u(rng);
    k.y = 240 + 230 * u(rng);
    k.scale = 2 + u(rng);
    k.orientation = 3 * u(rng);
    for (auto& b : k.descriptor) b = static_cast<uint8_t>(byte(rng));
    v.keypoints.push_back(k);
  }
  return v;
}

}  // namespace sppnet::test
