#pragma once
// Keypoints as the pinhole part of the camera sees them: the radial distortion of scene.h's Intrinsics removed,
// so that epipolar geometry and triangulation can use plain projective algebra. Without distortion (k1 = k2 = 0,
// the rendered scenes' PINHOLE camera) both functions are exact identities of the pinhole model.
#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

// Undistorted normalised coordinates u (x_cam = z·(u, 1)) of a pixel: fixed-point inversion of
// u_d = u·(1 + k1|u|² + k2|u|⁴), which converges for the mild distortion SfM cameras have.
Eigen::Vector2d normalised_point(const Intrinsics& K, const Eigen::Vector2d& pixel);

// The pixel a distortion-free camera with the same fx, fy, cx, cy would see: K·(u, 1).
Eigen::Vector2d undistorted_pixel(const Intrinsics& K, const Eigen::Vector2d& pixel);

}  // namespace sppnet::synth::mapping
