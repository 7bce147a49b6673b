#include "synth/synthesis/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <random>

namespace sppnet::synth {

namespace {

// Least-squares plane through `pts` (their centroid and the scatter's smallest principal direction). When the
// points lie on a line (the two smallest spreads both tiny) the plane is the one through that line whose normal
// is closest to `up`.
Plane least_squares_plane(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& up) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) scatter += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  Plane plane;
  const bool line_like = ev(1) <= 1e-6 * std::max(ev(2), 1e-300) || pts.size() < 3;
  if (line_like) {
    const Eigen::Vector3d along = eig.eigenvectors().col(2);
    Eigen::Vector3d n = up - up.dot(along) * along;
    if (n.norm() < 1e-9) n = eig.eigenvectors().col(0);
    plane.normal = n.normalized();
  } else {
    plane.normal = eig.eigenvectors().col(0).normalized();
  }
  if (plane.normal.dot(up) < 0) plane.normal = -plane.normal;
  plane.offset = plane.normal.dot(mean);
  return plane;
}

}  // namespace

Plane fit_plane_robust(const std::vector<Eigen::Vector3d>& points, double inlier_distance,
                       const Eigen::Vector3d& up_hint, uint64_t seed, int iterations) {
  if (points.empty()) return Plane{};
  const Eigen::Vector3d up = up_hint.norm() > 0 ? up_hint.normalized() : Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> best = points;
  if (points.size() >= 4) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
    std::size_t best_count = 0;
    for (int it = 0; it < iterations; ++it) {
      const Eigen::Vector3d& a = points[pick(rng)];
      const Eigen::Vector3d& b = points[pick(rng)];
      const Eigen::Vector3d& c = points[pick(rng)];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-12) continue;
      const Eigen::Vector3d u = n.normalized();
      std::size_t count = 0;
      for (const auto& p : points) count += std::abs(u.dot(p - a)) <= inlier_distance;
      if (count > best_count) {
        best_count = count;
        best.clear();
        for (const auto& p : points)
          if (std::abs(u.dot(p - a)) <= inlier_distance) best.push_back(p);
      }
    }
    if (best_count < 3) best = points;  // no plane explains three points: fall back to all of them
  }
  Plane plane = least_squares_plane(best, up);
  plane.inliers = 0;
  for (const auto& p : points) plane.inliers += std::abs(plane.distance(p)) <= inlier_distance;
  return plane;
}

}  // namespace sppnet::synth
