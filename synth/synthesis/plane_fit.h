#pragma once
// The ground plane of an outdoor trajectory (paper §4.1): a plane fitted robustly to the training camera centres,
// along which candidate poses are shifted and about whose normal they are turned.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace sppnet::synth {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double offset = 0;                                  // normal·X = offset on the plane
  std::size_t inliers = 0;
  double distance(const Eigen::Vector3d& X) const { return normal.dot(X) - offset; }
};

// RANSAC over triples of points (inlier threshold `inlier_distance`, fixed seed so the fit is repeatable), then a
// least-squares plane through the best set's inliers (the smallest principal direction of their scatter).
// Degenerate sets — fewer than 3 points, or points on a line — get the least-squares plane through all points
// that contains the line and is closest to horizontal in the frame's `up_hint` sense. The normal is oriented to
// have a non-negative dot product with `up_hint`.
Plane fit_plane_robust(const std::vector<Eigen::Vector3d>& points, double inlier_distance,
                       const Eigen::Vector3d& up_hint, uint64_t seed = 1, int iterations = 500);

}  // namespace sppnet::synth
