#include "synth/sfm/epipolar_verification.h"

#include <cmath>
#include <limits>

namespace sppnet::synth::mapping {

namespace {

Eigen::Matrix3d camera_matrix(const Intrinsics& K) {
  Eigen::Matrix3d m;
  m << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1;
  return m;
}

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

Eigen::Matrix3d fundamental_matrix(const Intrinsics& Ka, const Pose& a, const Intrinsics& Kb, const Pose& b) {
  // x_b = R_b·X + t_b = R·x_a + t with R = R_b·R_aᵀ, t = t_b − R·t_a.
  const Eigen::Matrix3d R = b.rotation() * a.rotation().transpose();
  const Eigen::Vector3d t = b.translation() - R * a.translation();
  const Eigen::Matrix3d E = cross_matrix(t) * R;
  return camera_matrix(Kb).inverse().transpose() * E * camera_matrix(Ka).inverse();
}

double sampson_distance(const Eigen::Matrix3d& F, const Eigen::Vector2d& xa, const Eigen::Vector2d& xb) {
  const Eigen::Vector3d pa = xa.homogeneous(), pb = xb.homogeneous();
  const Eigen::Vector3d Fa = F * pa, Fb = F.transpose() * pb;
  const double denom = Fa.x() * Fa.x() + Fa.y() * Fa.y() + Fb.x() * Fb.x() + Fb.y() * Fb.y();
  if (!(denom > 0)) return std::numeric_limits<double>::infinity();
  return std::abs(pb.dot(Fa)) / std::sqrt(denom);
}

std::vector<FeatureMatch> verify_epipolar(const std::vector<FeatureMatch>& matches,
                                          const std::vector<Eigen::Vector2d>& points_a,
                                          const std::vector<Eigen::Vector2d>& points_b, const Eigen::Matrix3d& F,
                                          double max_px) {
  std::vector<FeatureMatch> kept;
  for (const FeatureMatch& m : matches) {
    if (sampson_distance(F, points_a.at(m.a), points_b.at(m.b)) < max_px) kept.push_back(m);
  }
  return kept;
}

}  // namespace sppnet::synth::mapping
