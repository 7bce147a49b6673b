#pragma once
// Every conversion between a file format's conventions and ours (see docs/DESIGN.md, "Conventions").
// Pose member functions declared in scene.h are implemented in conventions.cpp too.
#include <utility>

#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth {

// VisualSFM measurements are relative to the image centre; ours are relative to the top-left corner of the
// top-left pixel. `origin` is the pixel that NVM's (0, 0) denotes: (width/2, height/2) unless FixedK gives one.
Eigen::Vector2d nvm_measurement_to_pixel(double mx, double my, const Eigen::Vector2d& origin);
Eigen::Vector2d pixel_to_nvm_measurement(const Eigen::Vector2d& pixel, const Eigen::Vector2d& origin);

// NVM's radial value r undistorts, on normalised coordinates (pixel offset from the principal point / focal):
// u_u = u_d·(1 + r·|u_d|²). It is dimensionless: COLMAP's NVM export writes −k of its SIMPLE_RADIAL model, and
// kapture's, LIMAP's and openMVS's readers take it so. Our model distorts: u_d = u·(1 + k1|u|² + k2|u|⁴).
// Inverting the series gives k1 = −r, k2 = 3·r² (exact to the fourth order in |u|), which is what we store.
std::pair<double, double> nvm_radial_to_k1k2(double r);

// VisualSFM's undistortion of a normalised, distorted coordinate (used by tests and diagnostics).
Eigen::Vector2d nvm_undistort(const Eigen::Vector2d& normalised, double r);

// Quaternion from (w, x, y, z) as files write it; Eigen's constructor takes the same order, its storage does not.
inline Eigen::Quaterniond quaternion_wxyz(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z);
}

// Poses as formats store them. NVM and Cambridge: world→camera q and centre c. COLMAP: world→camera q and t.
inline Pose pose_from_nvm(const Eigen::Quaterniond& q, const Eigen::Vector3d& c) { return Pose::from_qc(q, c); }
inline Pose pose_from_cambridge(const Eigen::Quaterniond& q, const Eigen::Vector3d& c) {
  return Pose::from_qc(q, c);
}
inline Pose pose_from_colmap(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) { return Pose::from_qt(q, t); }

// OpenCV puts pixel centres at integers ((0, 0) is the centre of the top-left pixel); we put them at +0.5.
inline Eigen::Vector2d opencv_pixel_to_pixel(double x, double y) { return {x + 0.5, y + 0.5}; }
// cv::SIFT in OpenCV 4.6 doubles the image by linear interpolation and maps the doubled pixel i back to i/2,
// while it samples the original at (i + 0.5)/2 − 0.5: every keypoint comes out 0.25 px too far right and down
// (opencv/opencv#23123, fixed only by the `enable_precise_upscale` option of later releases). Undo both.
inline constexpr double kOpenCvSiftUpscaleBias = 0.25;
inline Eigen::Vector2d opencv_sift_pixel_to_pixel(double x, double y) {
  return opencv_pixel_to_pixel(x - kOpenCvSiftUpscaleBias, y - kOpenCvSiftUpscaleBias);
}

// Keypoint orientation: radians in (−π, π], measured in the image from the +x axis towards +y (down), as
// COLMAP's atan2(a21, a11) gives it. OpenCV's KeyPoint::angle is degrees in [0, 360) in the same sense.
double opencv_angle_to_orientation(double degrees);
// Keypoint scale: the Gaussian σ of the detection in pixels (COLMAP's scale). OpenCV's KeyPoint::size is the
// diameter 2σ.
inline double opencv_size_to_scale(double size) { return size / 2; }
// COLMAP's affine keypoint shape A = [a11 a12; a21 a22] = scale·R(θ) for a similarity: scale = √|det A|
// (the geometric mean of the two axis scales when the shape is a general affinity), θ = atan2(a21, a11).
double colmap_affine_to_scale(double a11, double a12, double a21, double a22);
double colmap_affine_to_orientation(double a11, double a21);

// Files write quaternions with limited precision; anything this far from unit length is a wrong column, not
// rounding.
constexpr double kUnitQuaternionTolerance = 1e-2;
bool is_unit_quaternion(const Eigen::Quaterniond& q);

}  // namespace sppnet::synth
