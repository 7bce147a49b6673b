#pragma once
// The paper's feature-contribution map (§5, "Visualizing leveraged image features"), drawn for `sppnet viz`: each
// keypoint the network used is a filled disc whose radius and colour say how many max-pool units (over every pyramid
// level and channel) its grid cell won. Pure: an image and numbers in, a new image out (no files, no Vulkan).
//
// Layout. The output is the image (BGR; grey images are converted) with kStripHeight rows below it, so it is
// width × (height + kStripHeight): the strip holds the title line and the colour bar, labelled with the smallest
// and largest units of the kept keypoints.
// Markers. Keypoint k is at pixel (floor(x), floor(y)) (corner convention: pixel i spans [i, i+1)).
//   kept (kept[k]): a disc of radius max(2, round(max_radius·sqrt(units/max_units))) in contribution_colour of
//     (units − min)/(max − min) (1 when all are equal), with a black outline when the radius is ≥ 4; the largest
//     discs are drawn first so smaller ones stay visible on top. A kept keypoint whose cell won no units is drawn
//     like any other kept one (radius 2, the colour of 0 units on the bar).
//   not kept (another keypoint of its cell was the encoder's choice): one kDroppedColour pixel, drawn under all
//     discs.
// max_radius is half the smaller side of a grid cell, at least 3. With grid_lines the model's grid is drawn faintly
// (blended 25% towards white) under the markers.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/core/scene.h"

namespace sppnet::apps {

inline constexpr int kStripHeight = 40;
inline const cv::Vec3b kDroppedColour{160, 160, 160};  // BGR grey

// A perceptual ramp (dark blue-violet → teal → green → yellow, after matplotlib's viridis, from a few anchor colours
// interpolated linearly): t ∈ [0, 1] (clamped) → BGR.
cv::Vec3b contribution_colour(double t);

struct ContributionPlotInput {
  const cv::Mat* image = nullptr;                 // 8-bit, 1 or 3 channels
  std::span<const synth::Keypoint> keypoints;
  std::span<const int32_t> units;                 // per keypoint
  std::span<const uint8_t> kept;                  // per keypoint: 1 when it was its cell's choice
  uint32_t grid = 16;
  bool grid_lines = false;
  std::string title;
};

// Throws std::invalid_argument when the image is empty or not 8-bit 1/3-channel, or the spans' sizes differ.
cv::Mat plot_contributions(const ContributionPlotInput& in);

}  // namespace sppnet::apps
