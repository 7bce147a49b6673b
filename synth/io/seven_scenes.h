#pragma once
// Microsoft 7-Scenes: SCENE/TrainSplit.txt and TestSplit.txt list sequences, one a line (`sequence1` names the
// folder `seq-01`); each SCENE/seq-XX/ holds frame-XXXXXX.color.png, .depth.png and .pose.txt, the last a 4×4
// camera→world matrix written as 4 lines of 4 numbers. The map and the intrinsics come from a COLMAP model whose
// image names are `seq-XX/frame-XXXXXX.color.png`, which must be in the pose files' frame (triangulated with
// their poses, or aligned to them); the pose files give each view's pose, the frames of a test sequence that the
// model lacks included.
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

// A frame of a sequence folder with its pose file, which the model may lack (a map of the training frames only).
struct SevenScenesFrame {
  std::string name;       // "seq-02/frame-000000.color.png", as the model would name it
  std::string pose_file;  // path of its pose file, for messages
  Pose pose;
};

// A model and the pose files agree when the median gaps over the model's marked views stay within these (the
// pose files are in metres): a model in another frame (COLMAP's mapper picks its own origin, axes and scale) is
// off by far more, and its points would not match the pose files' poses.
constexpr double kSevenScenesFrameGapM = 0.1, kSevenScenesFrameGapDeg = 5;

struct SevenScenesReport {
  std::size_t train = 0, test = 0;  // views marked
  std::size_t unused = 0;           // views of sequences in neither split
  // Frames of TestSplit.txt's sequences with a pose file that the model lacks: tested with that pose.
  std::vector<SevenScenesFrame> held_out_test;
  std::size_t training_frames_outside = 0;  // frames of TrainSplit.txt's sequences with a pose file the model lacks
  std::size_t test_sequences = 0;                 // sequences TestSplit.txt lists
  std::vector<std::string> test_folders_missing;  // of those, the ones with no folder under the scene
  // The model's poses against the pose files over the marked views (both 0 when none is marked).
  double median_position_gap = 0, median_rotation_gap_deg = 0;
};

// Marks the map's views train (sequences of TrainSplit.txt) or test (TestSplit.txt), sets each marked view's
// pose from its pose file under `scene_dir`, and lists the test sequences' frames that the map lacks. FormatError:
// a sequence in both splits (naming the test split's line); a marked view whose name is not
// `seq-XX/frame-XXXXXX.color.png`, or a model whose poses are not in the pose files' frame (beyond
// kSevenScenesFrameGapM or kSevenScenesFrameGapDeg), naming `model_where` (the model folder); a bad pose file
// (naming it and the line). A test sequence without its folder is no error: report.test_folders_missing says so.
SevenScenesReport apply_seven_scenes(Map& map, const std::string& scene_dir, const std::string& model_where);

}  // namespace sppnet::synth::io
