#pragma once
// A tiny dataset written by the test itself: three drawn 320×240 PNG frames, and an SfM model of them whose
// measurements sit exactly on SIFT keypoints of those frames, as COLMAP text, NVM and a Cambridge scene.
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::test {

struct TinyDataset {
  static constexpr int kWidth = 320, kHeight = 240, kImages = 3, kPoints = 12;
  std::vector<std::string> names;  // "seq1/frame0000N.png"
  std::vector<synth::Pose> poses;
  std::vector<std::vector<synth::Keypoint>> keypoints;  // SIFT of each frame; point j is keypoints[i][j·3]

  // Draws the frames into `dir`/seq1/.
  explicit TinyDataset(const std::string& dir);

  const synth::Keypoint& measurement(int image, int point) const { return keypoints[image][point * 3]; }

  void write_colmap_text(const std::string& model_dir) const;
  // `extension` replaces .png in the names the NVM file gives (Cambridge's lists say .png, its NVM .jpg).
  void write_nvm(const std::string& path, const std::string& extension = ".png") const;
  // reconstruction.nvm (names .jpg), dataset_train.txt (frames 1, 2), dataset_test.txt (frame 3).
  void write_cambridge(const std::string& scene_dir) const;
  // A 7-Scenes scene in the dataset folder: TrainSplit.txt (sequence1), TestSplit.txt (sequence2),
  // seq-01/frame-00000{0,1} (frames 1, 2) and seq-02/frame-000000 (frame 3) as .color.png and .pose.txt, and a
  // COLMAP text model of them in `model_dir` (of frames 1 and 2 only when `training_frames_only`: the honest map).
  void write_seven_scenes(const std::string& model_dir, bool training_frames_only = false) const;
  // The 7-Scenes name of frame i: "seq-01/frame-000000.color.png" …
  static std::string seven_scenes_name(int image);

  std::string root;  // the dataset folder
};

}  // namespace sppnet::test
