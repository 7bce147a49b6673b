#pragma once
// The camera paths of a demo place, from its description alone (never tuned to any method): the training path
// is an ellipse walked once with the camera looking out at the walls; the test path is its parallel curve
// `offset` further in, the camera turned `turn_deg` away, so test views are unlike any training view. Both carry
// a small smooth jitter (periodic, so the loop closes) drawn from the seed, so the frames are not coplanar.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "synth/render/scene_description.h"
#include "synth/core/scene.h"

namespace sppnet::synth::render {

// The camera at `centre` looking along yaw (radians from +x towards +y), pitch (up) and roll: camera x right,
// y down, z forward, as COLMAP's and OpenCV's cameras are.
Pose look_pose(const Eigen::Vector3d& centre, double yaw, double pitch, double roll);

// `frames` poses of each path (frames ≥ 1); the description's own counts when the caller has no other.
std::vector<Pose> train_poses(const SceneDescription& scene, int frames, uint64_t seed);
std::vector<Pose> test_poses(const SceneDescription& scene, int frames, uint64_t seed);

// Every pose outside every solid and at least the scene's clearance from every surface; otherwise a FormatError
// naming the description, the path's frame and the surface (a description whose paths run into its geometry).
void check_clearance(const SceneDescription& scene, const std::vector<Pose>& poses, const std::string& path_name);

}  // namespace sppnet::synth::render
