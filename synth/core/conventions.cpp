#include "synth/core/conventions.h"

#include <algorithm>
#include <cmath>

namespace sppnet::synth {

Eigen::Matrix3d Pose::rotation() const { return q.toRotationMatrix(); }

Eigen::Vector3d Pose::translation() const { return -(rotation() * c); }

Eigen::Vector3d Pose::to_camera(const Eigen::Vector3d& X) const { return rotation() * (X - c); }

Pose Pose::from_qt(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Pose p;
  p.q = q.normalized();
  p.c = -(p.q.toRotationMatrix().transpose() * t);
  return p;
}

Pose Pose::from_qc(const Eigen::Quaterniond& q, const Eigen::Vector3d& c) {
  Pose p;
  p.q = q.normalized();
  p.c = c;
  return p;
}

Pose Pose::from_camera_to_world(const Eigen::Matrix4d& T) {
  // T maps camera to world: X = R_cw·x_cam + c, so R (world→camera) = R_cwᵀ and the centre is T's last column.
  const Eigen::Matrix3d R_cw = T.topLeftCorner<3, 3>();
  Pose p;
  p.q = Eigen::Quaterniond(Eigen::Matrix3d(R_cw.transpose())).normalized();
  p.c = T.topRightCorner<3, 1>();
  return p;
}

Eigen::Matrix4d Pose::camera_to_world() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation().transpose();
  T.topRightCorner<3, 1>() = c;
  return T;
}

Eigen::Vector2d normalised_point(const Intrinsics& K, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d distorted((pixel.x() - K.cx) / K.fx, (pixel.y() - K.cy) / K.fy);
  if (K.k1 == 0 && K.k2 == 0) return distorted;
  Eigen::Vector2d u = distorted;
  for (int i = 0; i < 20; ++i) {
    const double r2 = u.squaredNorm();
    u = distorted / (1 + K.k1 * r2 + K.k2 * r2 * r2);
  }
  return u;
}

std::optional<Eigen::Vector2d> project(const Intrinsics& K, const Pose& pose, const Eigen::Vector3d& X) {
  const Eigen::Vector3d x = pose.to_camera(X);
  if (!(x.z() > 0)) return std::nullopt;
  const Eigen::Vector2d u = x.head<2>() / x.z();
  const double s = u.squaredNorm();
  const Eigen::Vector2d d = u * (1.0 + K.k1 * s + K.k2 * s * s);
  return Eigen::Vector2d(K.fx * d.x() + K.cx, K.fy * d.y() + K.cy);
}

double position_error(const Pose& a, const Pose& b) { return (a.c - b.c).norm(); }

uint64_t name_hash(const std::string& name) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (const unsigned char ch : name) h = (h ^ ch) * 0x100000001B3ull;
  return h;
}

Eigen::Vector3d position_error_in_camera(const Pose& truth, const Pose& estimate) {
  return truth.rotation() * (estimate.c - truth.c);
}

double rotation_error_deg(const Pose& a, const Pose& b) {
  // |⟨q, q̂⟩| makes q and −q the same rotation; clamp because rounding can push the dot past 1.
  const double d = std::min(1.0, std::abs(a.q.normalized().dot(b.q.normalized())));
  return 2.0 * std::acos(d) * 180.0 / M_PI;
}

Eigen::Vector2d nvm_measurement_to_pixel(double mx, double my, const Eigen::Vector2d& origin) {
  return Eigen::Vector2d(mx, my) + origin;
}

Eigen::Vector2d pixel_to_nvm_measurement(const Eigen::Vector2d& pixel, const Eigen::Vector2d& origin) {
  return pixel - origin;
}

std::pair<double, double> nvm_radial_to_k1k2(double r) { return {-r, 3.0 * r * r}; }

Eigen::Vector2d nvm_undistort(const Eigen::Vector2d& normalised, double r) {
  return normalised * (1.0 + r * normalised.squaredNorm());
}

bool is_unit_quaternion(const Eigen::Quaterniond& q) {
  const double n = q.norm();
  return std::isfinite(n) && std::abs(n - 1.0) <= kUnitQuaternionTolerance;
}

double opencv_angle_to_orientation(double degrees) {
  double r = std::remainder(degrees * (M_PI / 180.0), 2 * M_PI);  // [−π, π]
  if (r <= -M_PI) r += 2 * M_PI;
  return r;
}

double colmap_affine_to_scale(double a11, double a12, double a21, double a22) {
  return std::sqrt(std::abs(a11 * a22 - a12 * a21));
}

double colmap_affine_to_orientation(double a11, double a21) { return std::atan2(a21, a11); }

}  // namespace sppnet::synth
