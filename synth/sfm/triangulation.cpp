#include "synth/sfm/triangulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "synth/sfm/undistortion.h"

namespace sppnet::synth::mapping {

std::optional<Eigen::Vector3d> triangulate_linear(const std::vector<Pose>& poses,
                                                  const std::vector<Eigen::Vector2d>& normalised) {
  // Each observation gives u·(P₃·X) − P₁·X = 0 and v·(P₃·X) − P₂·X = 0; rows are scaled to unit length so that no
  // camera weighs more for being far from the origin.
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = poses[i].rotation();
    P.col(3) = poses[i].translation();
    for (int r = 0; r < 2; ++r) {
      Eigen::Matrix<double, 1, 4> row = normalised[i][r] * P.row(2) - P.row(r);
      const double n = row.norm();
      if (n > 0) row /= n;
      normal += row.transpose() * row;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(normal);
  const Eigen::Vector4d X = solver.eigenvectors().col(0);  // smallest eigenvalue first
  if (!(std::abs(X.w()) > 1e-12 * X.head<3>().norm())) return std::nullopt;
  const Eigen::Vector3d point = X.head<3>() / X.w();
  if (!point.allFinite()) return std::nullopt;
  return point;
}

Eigen::Vector3d refine_point(const Eigen::Vector3d& start, const std::vector<Pose>& poses,
                             const std::vector<Intrinsics>& cameras, const std::vector<Eigen::Vector2d>& pixels,
                             int iterations) {
  Eigen::Vector3d X = start;
  std::vector<Eigen::Matrix3d> rotations;
  rotations.reserve(poses.size());
  for (const Pose& p : poses) rotations.push_back(p.rotation());
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d x = rotations[i] * X + poses[i].translation();
      if (!(x.z() > 0)) continue;  // behind the camera: no useful gradient; the depth check judges it later
      const Intrinsics& K = cameras[i];
      const double iz = 1 / x.z();
      const Eigen::Vector2d r(K.fx * x.x() * iz + K.cx - pixels[i].x(), K.fy * x.y() * iz + K.cy - pixels[i].y());
      Eigen::Matrix<double, 2, 3> dproj;  // ∂pixel/∂x_cam
      dproj << K.fx * iz, 0, -K.fx * x.x() * iz * iz, 0, K.fy * iz, -K.fy * x.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> J = dproj * rotations[i];
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    X += step;
    if (step.norm() < 1e-12 * (1 + X.norm())) break;
  }
  return X;
}

namespace {

double ray_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / std::numbers::pi;
}

}  // namespace

TriangulationResult triangulate_track(const std::vector<View>& views, const std::vector<Observation>& track,
                                      const TriangulationOptions& options) {
  std::vector<Observation> kept = track;
  TriangulationResult result;
  while (kept.size() >= std::max<std::size_t>(options.min_views, 2)) {
    std::vector<Pose> poses;
    std::vector<Intrinsics> cameras;
    std::vector<Eigen::Vector2d> normalised, ideal, measured;
    for (const Observation& o : kept) {
      const View& v = views[o.view];
      const Keypoint& k = v.keypoints[o.keypoint];
      poses.push_back(v.pose);
      cameras.push_back(v.intrinsics);
      measured.emplace_back(k.x, k.y);
      normalised.push_back(normalised_point(v.intrinsics, measured.back()));
      ideal.push_back(undistorted_pixel(v.intrinsics, measured.back()));
    }
    const std::optional<Eigen::Vector3d> linear = triangulate_linear(poses, normalised);
    if (!linear) {
      result.failure = TriangulationFailure::small_angle;  // parallel rays: a point at infinity
      return result;
    }
    const Eigen::Vector3d X = refine_point(*linear, poses, cameras, ideal, options.refine_iterations);

    // An observation behind its camera has an infinite error, so it is the first to go; then the worst one over
    // the limit, one at a time, since a single wrong observation drags the solution away from all the others.
    std::vector<double> errors(kept.size());
    std::size_t worst = 0;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const std::optional<Eigen::Vector2d> px = project(cameras[i], poses[i], X);
      const double e = px ? (*px - measured[i]).norm() : std::numeric_limits<double>::infinity();
      errors[i] = std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
      if (errors[i] > errors[worst]) worst = i;
    }
    if (errors[worst] >= options.max_reprojection_px) {
      kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(worst));
      continue;
    }
    double max_angle = 0;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      for (std::size_t j = i + 1; j < kept.size(); ++j) {
        max_angle = std::max(max_angle, ray_angle_deg(X - poses[i].c, X - poses[j].c));
      }
    }
    if (max_angle < options.min_angle_deg) {
      result.failure = TriangulationFailure::small_angle;
      return result;
    }
    result.point = TriangulatedPoint{X, std::move(kept), std::move(errors)};
    return result;
  }
  result.failure = TriangulationFailure::too_few_views;
  return result;
}

}  // namespace sppnet::synth::mapping
