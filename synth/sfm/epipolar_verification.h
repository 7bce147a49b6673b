#pragma once
// Geometric verification of putative matches with KNOWN poses: the fundamental matrix follows from the two poses
// and cameras, so nothing is estimated and no outlier can bend the model (as RANSAC on F could). A true match
// lies on its epipolar line up to the keypoints' noise; a wrong one almost never does.
#include <vector>

#include <Eigen/Core>

#include "synth/sfm/feature_matching.h"
#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

inline constexpr double kEpipolarThresholdPx = 2.0;

// F with x_bᵀ·F·x_a = 0 for undistorted pixels x = (x, y, 1) (undistortion.h) of one world point seen by camera
// a (intrinsics Ka, pose a) and camera b: F = Kb⁻ᵀ·[t]ₓ·R·Ka⁻¹ with (R, t) the motion from a's frame to b's.
// Zero when the two centres coincide (no epipolar geometry).
Eigen::Matrix3d fundamental_matrix(const Intrinsics& Ka, const Pose& a, const Intrinsics& Kb, const Pose& b);

// Sampson distance of a correspondence (pixels): the first-order distance of (x_a, x_b) to the nearest pair that
// satisfies the epipolar constraint. Infinite when F says nothing about the pair (F = 0).
double sampson_distance(const Eigen::Matrix3d& F, const Eigen::Vector2d& xa, const Eigen::Vector2d& xb);

// The matches whose Sampson distance is below `max_px`, in their order. `points_a` and `points_b` are the
// undistorted keypoint pixels of the two images, indexed by FeatureMatch::a and ::b.
std::vector<FeatureMatch> verify_epipolar(const std::vector<FeatureMatch>& matches,
                                          const std::vector<Eigen::Vector2d>& points_a,
                                          const std::vector<Eigen::Vector2d>& points_b, const Eigen::Matrix3d& F,
                                          double max_px = kEpipolarThresholdPx);

}  // namespace sppnet::synth::mapping
