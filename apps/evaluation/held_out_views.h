#pragma once
// Test images that the reconstruction does not hold. Honest protocols build the map from the training images
// only, so the test images are not in it; their poses come from where the dataset keeps them (a Cambridge-style
// list, a second COLMAP model), their camera is the scene camera unless the source gives one, and their
// keypoints are extracted like every other view's (import_pipeline.h).
#include <optional>
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::apps {

struct TestPose {
  std::string name;                             // as the source spells it
  synth::Pose pose;
  std::optional<synth::Intrinsics> intrinsics;  // a COLMAP model's own camera; none from a list
  std::string where;                            // "list.txt:12" or "model image 3", for messages
};

// `import colmap --test-poses PATH`: a COLMAP model when PATH is a folder (text or binary), else a Cambridge-style
// list (3 header lines, then `name X Y Z W P Q R`).
std::vector<TestPose> read_test_poses(const std::string& path);

// The scene camera: the first training view's intrinsics (datasets use one camera). std::invalid_argument naming
// `source` when no view trains.
synth::Intrinsics scene_camera(const synth::Map& map, const std::string& source);

// Marks the map's views named by `poses` test (exactly, or ignoring the extension) and every other view train;
// returns the poses the map does not hold. Two poses naming one image is a FormatError naming `path` and where.
std::vector<TestPose> split_by_test_poses(synth::Map& map, const std::vector<TestPose>& poses, const std::string& path);

// Views of the test poses, test = true, with `camera` unless a pose has its own intrinsics.
std::vector<synth::View> held_out_views(const std::vector<TestPose>& poses, const synth::Intrinsics& camera);

}  // namespace sppnet::apps
