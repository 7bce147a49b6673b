#pragma once
// How much a synthetic view looks like the real image at the same pose, measured on the keypoints: for every test
// view with its real SIFT keypoints, the synthetic view at its pose (synth/synthesis/views_at_poses.h) is compared
// keypoint by keypoint and cell by cell. Per view and as medians over the views:
//   - the share of projected map points within 2 and 4 px of a real keypoint (where the map is, is it right?),
//   - the share of synthetic keypoints within 4 px of a real one, the paper's random outliers left out (they are
//     at chance by design), and that share for each kind (projected, outlier, homography, fill),
//   - the share of real keypoints within 4 px of a synthetic one (the outliers left out again): what the real
//     image holds that the synthetic view lacks,
//   - the orientation of the projected map points that have a real keypoint of like scale (within a factor 1.5)
//     within 2 px: the median angle to the nearest such keypoint's orientation (SIFT may give one place several),
//   - the Jaccard index of the grid cells (the encoder's grid) that hold a keypoint in each,
//   - the keypoint counts, and the scale distributions (quantiles over every view's keypoints) of both.
// `sppnet eval --views synthetic-test` prints it and writes it as JSON and CSV; fit and the demo report it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "synth/core/scene.h"
#include "synth/synthesis/views_at_poses.h"

namespace sppnet::apps {

inline constexpr const char* kRealismKindNames[] = {"projected", "outlier", "homography", "fill"};

struct ViewRealism {
  std::string name;
  std::size_t real = 0, synthetic = 0;                 // keypoints (synthetic: all kinds)
  std::array<std::size_t, 4> kind_count{};             // synthetic keypoints by kind (kRealismKindNames)
  std::array<double, 4> kind_near_4px{};               // share of each kind within 4 px of a real keypoint
  double projected_near_2px = 0, projected_near_4px = 0;
  double synthetic_near_4px = 0;                       // outliers left out
  double real_near_4px = 0;                            // real keypoints within 4 px of a synthetic one (no outliers)
  double cell_jaccard = 0;                             // non-empty cells of the encoder's grid
  std::size_t orientation_pairs = 0;                   // projected points with a like real keypoint within 2 px
  double orientation_deg = 0;                          // their median angle to its orientation (0 when none)
};

struct RealismReport {
  uint32_t grid = 0;
  std::vector<ViewRealism> views;
  std::size_t rejected = 0;  // test poses that gave no synthetic view
  // Scale quantiles (kScaleQuantiles) over every view's keypoints: real, and synthetic without the outliers.
  std::vector<double> real_scales, synthetic_scales;
  std::string options;  // what the synthetic views were made with, in words

  nlohmann::json json() const;    // {"grid", "views", "rejected", "median": {…}, "scale_quantiles": {…}, "per_view": […]}
  std::string csv() const;        // one row per view
};

// What eval, fit and the demo print of a report's json().
std::vector<std::string> realism_summary_lines(const nlohmann::json& report);

inline constexpr double kScaleQuantiles[] = {0.1, 0.25, 0.5, 0.75, 0.9};

// `real` are the test views (their SIFT keypoints), `synthetic` the views at their poses (matched by name),
// `grid` the encoder's grid.
RealismReport measure_realism(const std::vector<synth::View>& real, const synth::ViewsAtPoses& synthetic, uint32_t grid);

}  // namespace sppnet::apps
