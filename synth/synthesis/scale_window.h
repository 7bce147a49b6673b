#pragma once
// The scale window of the projection criterion (SelectionOptions::min/max_scale_px) in the units of the detector
// that made the map's keypoints. The paper's [1.25, 120] px was set for VisualSFM's SIFT; OpenCV's SIFT (upsampled
// first octave) detects down to σ ≈ 0.8 px, so with the paper's window a synthetic view lacks the finest third of
// what a real image holds. The detector's window is where its own keypoints lie: the 0.5th to the 99.5th
// percentile of the training keypoints' scales (not in the paper).
#include <optional>
#include <utility>

#include "synth/core/scene.h"

namespace sppnet::synth {

inline constexpr double kDetectorWindowLow = 0.005, kDetectorWindowHigh = 0.995;

// [low, high] in pixels over the map's training keypoints of known scale; none when no keypoint has one (an SfM
// import without SIFT scales).
std::optional<std::pair<double, double>> detector_scale_window(const Map& map);

}  // namespace sppnet::synth
