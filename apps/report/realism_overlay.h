#pragma once
// A synthetic view drawn over the real image at its pose, for `sppnet viz --synthetic`: where the synthesis puts
// keypoints against where the detector found them. Pure: an image and keypoints in, a new image out.
//
// Layout: the image, dimmed to 60 % grey so the markers stand out, with kStripHeight rows below it for the title and
// the legend. Real keypoints: white rings of radius 3; synthetic ones: filled discs of radius 2 in their kind's
// colour (kOverlayKindColours: projected green, outlier red, homography blue, fill orange), drawn in that order.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/core/scene.h"

namespace sppnet::apps {

inline const std::array<cv::Vec3b, 4> kOverlayKindColours = {cv::Vec3b{60, 200, 60}, cv::Vec3b{60, 60, 230},
                                                             cv::Vec3b{230, 120, 40}, cv::Vec3b{20, 160, 250}};

struct RealismOverlayInput {
  const cv::Mat* image = nullptr;             // 8-bit, 1 or 3 channels
  const std::vector<synth::Keypoint>* real = nullptr;
  const synth::View* synthetic = nullptr;
  std::array<uint32_t, 4> kinds{};            // the synthetic keypoints' kinds, in order (views_at_poses.h)
  std::string title;
};

cv::Mat plot_realism_overlay(const RealismOverlayInput& in);

}  // namespace sppnet::apps
