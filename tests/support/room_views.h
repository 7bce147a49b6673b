#pragma once
// Views whose keypoints depend on the pose, for tests that demand something be learnt: a room of textured walls
// (random 3-D points with random descriptors on four walls), seen by cameras walking an ellipse in its middle,
// each looking outwards. Each view holds the walls' points that project into its 640×480 image, with the
// descriptor of the point, so a network can tell poses apart from what is seen. Seeded, so failures reproduce.
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "synth/core/scene.h"

namespace sppnet::test {

struct RoomPath {
  double semi_x = 1.5, semi_y = 1.0;                  // the ellipse's semi-axes (metres)
  Eigen::Vector3d centre = Eigen::Vector3d(10, -4, 1.5);  // far from the origin, as a real scene's frame can be
  double room_x = 5, room_y = 4;                      // the walls' half-extents around the centre
  int wall_points = 800;
};

inline std::vector<synth::View> room_views(int count, uint32_t seed, const RoomPath& path = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), unit(0, 1), angle(-3.14159, 3.14159);
  std::uniform_int_distribution<int> byte(0, 255);
  struct WallPoint {
    Eigen::Vector3d x;
    double orientation;
    std::array<uint8_t, 128> descriptor;
  };
  std::vector<WallPoint> points(size_t(path.wall_points));
  for (size_t i = 0; i < points.size(); ++i) {
    const int wall = int(i % 4);
    const double along = u(rng), height = -1.5 + 2.5 * unit(rng);
    Eigen::Vector3d p = wall == 0   ? Eigen::Vector3d(path.room_x, along * path.room_y, height)
                        : wall == 1 ? Eigen::Vector3d(-path.room_x, along * path.room_y, height)
                        : wall == 2 ? Eigen::Vector3d(along * path.room_x, path.room_y, height)
                                    : Eigen::Vector3d(along * path.room_x, -path.room_y, height);
    points[i].x = path.centre + p;
    points[i].orientation = angle(rng);
    for (auto& d : points[i].descriptor) d = static_cast<uint8_t>(byte(rng));
  }
  std::vector<synth::View> views(static_cast<size_t>(count));
  const Eigen::Vector3d up(0, 0, 1);
  for (int i = 0; i < count; ++i) {
    synth::View& v = views[size_t(i)];
    const double theta = 2 * 3.14159265358979 * (i + 0.3 * unit(rng)) / count;
    v.name = "room" + std::to_string(i);
    v.intrinsics = {640, 480, 500, 500, 320, 240, 0, 0};
    v.train = true;
    v.pose.c = path.centre + Eigen::Vector3d(path.semi_x * std::cos(theta), path.semi_y * std::sin(theta), 0);
    const Eigen::Vector3d forward(std::cos(theta), std::sin(theta), 0);  // outwards
    const Eigen::Vector3d right = forward.cross(up).normalized(), down = forward.cross(right);
    Eigen::Matrix3d R;  // world → camera: rows are the camera's axes (x right, y down, z forward)
    R.row(0) = right.transpose();
    R.row(1) = down.transpose();
    R.row(2) = forward.transpose();
    v.pose.q = Eigen::Quaterniond(R).normalized();
    for (const WallPoint& p : points) {
      const Eigen::Vector3d x = R * (p.x - v.pose.c);
      if (x.z() < 0.2) continue;
      const double px = 500 * x.x() / x.z() + 320, py = 500 * x.y() / x.z() + 240;
      if (px < 0 || px >= 640 || py < 0 || py >= 480) continue;
      synth::Keypoint k;
      k.x = px;
      k.y = py;
      k.scale = 1 + 8 / x.z();
      k.orientation = p.orientation;
      k.descriptor = p.descriptor;
      v.keypoints.push_back(k);
    }
  }
  return views;
}

}  // namespace sppnet::test
