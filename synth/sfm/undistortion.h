#pragma once
// Keypoints as the pinhole part of the camera sees them: the radial distortion of scene.h's Intrinsics removed,
// so that epipolar geometry and triangulation can use plain projective algebra. Without distortion (k1 = k2 = 0,
// the rendered scenes' PINHOLE camera) both functions are exact identities of the pinhole model.
#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

// The undistorted normalised coordinates of a pixel are synth::normalised_point (synth/core/scene.h).

// The pixel a distortion-free camera with the same fx, fy, cx, cy would see: K·(u, 1).
Eigen::Vector2d undistorted_pixel(const Intrinsics& K, const Eigen::Vector2d& pixel);

}  // namespace sppnet::synth::mapping
