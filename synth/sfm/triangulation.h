#pragma once
// 3D points from tracks seen by cameras of KNOWN pose: linear triangulation (DLT) over every observation, a few
// Gauss–Newton steps on the reprojection error, then the checks that make a point trustworthy: in front of every
// camera that keeps it, reprojecting within a few pixels in each (the worst observation is dropped and the point
// re-solved until all agree), seen from directions far enough apart that its depth is determined, and by enough
// views.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

struct TriangulationOptions {
  double max_reprojection_px = 2.0;  // per kept observation
  double min_angle_deg = 2.0;        // largest angle between two kept viewing rays
  std::size_t min_views = 2;
  int refine_iterations = 5;         // Gauss–Newton steps after the DLT
};

// Where a point fails, for the summary.
enum class TriangulationFailure { too_few_views, small_angle };

struct TriangulatedPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::vector<Observation> track;          // the observations kept, in the input's order
  std::vector<double> reprojection_px;     // per kept observation
};

struct TriangulationResult {
  std::optional<TriangulatedPoint> point;
  TriangulationFailure failure = TriangulationFailure::too_few_views;  // meaningful when no point
};

// Linear triangulation from normalised undistorted coordinates u_i (x_cam = z·(u_i, 1)) in cameras [R_i | t_i]:
// the homogeneous least-squares point, or nothing when it lies at infinity.
std::optional<Eigen::Vector3d> triangulate_linear(const std::vector<Pose>& poses,
                                                  const std::vector<Eigen::Vector2d>& normalised);

// Gauss–Newton on the pixel reprojection error of a distortion-free camera (undistorted pixels), from `start`.
Eigen::Vector3d refine_point(const Eigen::Vector3d& start, const std::vector<Pose>& poses,
                             const std::vector<Intrinsics>& cameras, const std::vector<Eigen::Vector2d>& pixels,
                             int iterations);

// One track of `views` (poses, intrinsics, keypoints) as described above. Reprojection errors are measured with
// scene.h's full camera model against the keypoints' own pixels.
TriangulationResult triangulate_track(const std::vector<View>& views, const std::vector<Observation>& track,
                                      const TriangulationOptions& options = {});

}  // namespace sppnet::synth::mapping
