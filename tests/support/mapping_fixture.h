#pragma once
// Known geometry for the mapping tests: cameras looking at a cloud of points, their exact projections, and
// descriptors that are unique per point (with a little per-view noise), so every piece can be checked against
// the truth it should recover.
#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "synth/core/scene.h"

namespace sppnet::test {

inline synth::Intrinsics mapping_camera(double k1 = 0) {
  return {.width = 640, .height = 480, .fx = 500, .fy = 510, .cx = 321.5, .cy = 238.25, .k1 = k1};
}

// A camera at `centre` looking at `target` (image y along world +y, as the rendered scenes have it).
inline synth::Pose look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return synth::Pose::from_qc(Eigen::Quaterniond(r), centre);
}

// Points in a box 6–10 units in front of the origin.
inline std::vector<Eigen::Vector3d> point_cloud(std::size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-2.5, 2.5), z(6, 10);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(xy(rng), xy(rng) * 0.7, z(rng));
  return out;
}

// A random SIFT-like descriptor (entries 0..80, norm well under uint8's limit).
inline std::array<uint8_t, 128> random_descriptor(std::mt19937& rng) {
  std::uniform_int_distribution<int> v(0, 80);
  std::array<uint8_t, 128> d{};
  for (uint8_t& x : d) x = static_cast<uint8_t>(v(rng));
  return d;
}

// `d` with each entry moved by at most ±`amount`.
inline std::array<uint8_t, 128> perturbed(const std::array<uint8_t, 128>& d, int amount, std::mt19937& rng) {
  std::uniform_int_distribution<int> v(-amount, amount);
  std::array<uint8_t, 128> out = d;
  for (uint8_t& x : out) x = static_cast<uint8_t>(std::clamp(int(x) + v(rng), 0, 255));
  return out;
}

}  // namespace sppnet::test
