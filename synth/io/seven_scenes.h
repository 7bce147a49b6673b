#pragma once
// Microsoft 7-Scenes: SCENE/TrainSplit.txt and TestSplit.txt list sequences, one a line (`sequence1` names the
// folder `seq-01`); each SCENE/seq-XX/ holds frame-XXXXXX.color.png, .depth.png and .pose.txt, the last a 4×4
// camera→world matrix written as 4 lines of 4 numbers. The map and the intrinsics come from a COLMAP model whose
// image names are `seq-XX/frame-XXXXXX.color.png`; the pose files give each view's pose.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

struct SequenceEntry {
  std::string folder;     // "seq-01"
  std::size_t line = 0;   // where it came from, for messages
};

// One `sequenceN` a line (N from 1 to 99); blank lines and `#` comments are skipped. A sequence listed twice
// is a FormatError naming the line.
std::vector<SequenceEntry> read_seven_scenes_split(const std::string& path);

// Rows of a camera→world rigid transform. Its rotation must be orthonormal with determinant +1 and its last
// row 0 0 0 1, each within kSevenScenesRigidTolerance; anything else is a FormatError naming the line.
constexpr double kSevenScenesRigidTolerance = 1e-3;
Eigen::Matrix4d read_seven_scenes_pose_matrix(const std::string& path);
Pose read_seven_scenes_pose(const std::string& path);

// "seq-01/frame-000000.color.png" → "seq-01/frame-000000.pose.txt"; empty when the name is not a 7-Scenes
// colour frame.
std::string seven_scenes_pose_file(const std::string& view_name);

struct SevenScenesReport {
  std::size_t train = 0, test = 0;  // views marked
  std::size_t unused = 0;           // views of sequences in neither split
};

// Marks the map's views train (sequences of TrainSplit.txt) or test (TestSplit.txt) and sets each marked
// view's pose from its pose file under `scene_dir`. A sequence in both splits is a FormatError naming the test
// split's line; a marked view whose name is not `seq-XX/frame-XXXXXX.color.png` is a FormatError naming
// `model_where` (the model folder).
SevenScenesReport apply_seven_scenes(Map& map, const std::string& scene_dir, const std::string& model_where);

}  // namespace sppnet::synth::io
