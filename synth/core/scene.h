#pragma once
// Plain scene data shared by synth/ and net/: cameras, poses, keypoints, views and the SfM map.
// No behaviour beyond conversions; every convention conversion is implemented in conventions.cpp.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sppnet::synth {

// Pinhole camera with two radial coefficients on normalised coordinates:
// u_d = u·(1 + k1·|u|² + k2·|u|⁴), pixel = (fx·u_d.x + cx, fy·u_d.y + cy).
// Pixels: (0, 0) is the top-left corner of the top-left pixel, so its centre is (0.5, 0.5).
struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0;

  bool operator==(const Intrinsics&) const = default;
};

// World→camera rotation q (unit, w x y z) and camera centre c in world coordinates: x_cam = R·X + t, t = −R·c.
struct Pose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();

  Eigen::Matrix3d rotation() const;      // R (world→camera)
  Eigen::Vector3d translation() const;   // t = −R·c
  Eigen::Vector3d to_camera(const Eigen::Vector3d& X) const;  // R·X + t

  // COLMAP-style (q, t), t = −R·c. q is normalised.
  static Pose from_qt(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);
  // NVM/Cambridge-style (q, c). q is normalised.
  static Pose from_qc(const Eigen::Quaterniond& q, const Eigen::Vector3d& c);
  // 7-Scenes-style camera→world rigid transform [Rᵀ | c; 0 0 0 1].
  static Pose from_camera_to_world(const Eigen::Matrix4d& T);
  Eigen::Matrix4d camera_to_world() const;

  bool operator==(const Pose& o) const { return q.coeffs() == o.q.coeffs() && c == o.c; }
};

// Pixel of world point X, or nothing when X is not in front of the camera (z ≤ 0).
std::optional<Eigen::Vector2d> project(const Intrinsics& K, const Pose& pose, const Eigen::Vector3d& X);
// Undistorted normalised coordinates u (x_cam = z·(u, 1)) of a pixel: project's distortion inverted by fixed-point
// iteration of u_d = u·(1 + k1|u|² + k2|u|⁴), which converges for the mild distortion SfM cameras have.
Eigen::Vector2d normalised_point(const Intrinsics& K, const Eigen::Vector2d& pixel);

double position_error(const Pose& a, const Pose& b);        // ‖c − ĉ‖
double rotation_error_deg(const Pose& a, const Pose& b);    // 2·acos(|⟨q, q̂⟩|), degrees, sign-free
// FNV-1a of a view's name: what seeds that follow a view (not its place in a list) derive from.
uint64_t name_hash(const std::string& name);

// ĉ − c in the axes of camera `truth` (x right, y down, z forward): which way an estimate is off, e.g. along the
// optical axis (depth) or across it.
Eigen::Vector3d position_error_in_camera(const Pose& truth, const Pose& estimate);

struct Keypoint {
  double x = 0, y = 0;        // pixels, corner convention
  double scale = 0;           // SIFT scale in pixels; 0 when unknown (imported SfM measurements)
  double orientation = 0;     // radians
  std::array<uint8_t, 128> descriptor{};  // zeros until SIFT fills it

  bool operator==(const Keypoint&) const = default;
};

struct View {
  std::string name;           // image path relative to the dataset root, as the source spells it
  Intrinsics intrinsics;
  Pose pose;
  std::vector<Keypoint> keypoints;
  bool train = false;
  bool test = false;
  bool synthetic = false;

  bool operator==(const View&) const = default;
};

struct Observation {
  uint32_t view = 0;          // index into Map::views
  uint32_t keypoint = 0;      // index into that view's keypoints

  bool operator==(const Observation&) const = default;
};

struct MapPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{};
  std::vector<Observation> track;

  bool operator==(const MapPoint&) const = default;
};

// An SfM reconstruction: 3D points with their observations in the reconstructed views.
struct Map {
  std::vector<MapPoint> points;
  std::vector<View> views;

  bool operator==(const Map&) const = default;
};

}  // namespace sppnet::synth
