#pragma once
// Summary statistics of per-frame pose errors, the numbers `sppnet eval` reports. Pure functions on plain numbers.
//
// Conventions:
// - The median of an even count is the mean of the two middle values.
// - A frame is accurate at a threshold when position error ≤ position_m AND rotation error ≤ rotation_deg: both
//   bounds are inclusive, so a frame exactly at 0.25 m / 2° counts at (0.25 m, 2°).
// - Non-finite errors (a diverged model) count as infinitely wrong: they sort last, fail every threshold and make
//   the mean +∞. They never reach the CDF curve, which then ends below 1.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace sppnet::apps {

struct Threshold {
  double position_m = 0, rotation_deg = 0;
};

// The usual thresholds of the pose-regression literature: fine, medium, coarse.
inline constexpr std::array<Threshold, 3> kStandardThresholds{{{0.25, 2}, {0.5, 5}, {5, 10}}};

struct Accuracy {
  Threshold threshold;
  std::size_t frames = 0;  // frames within both bounds
  double fraction = 0;     // frames / all frames
};

struct PoseMetrics {
  std::size_t views = 0;
  double median_position_m = 0, median_rotation_deg = 0;
  double mean_position_m = 0, mean_rotation_deg = 0;
  std::vector<Accuracy> accuracy;  // one per threshold, in the order given
};

// std::invalid_argument when `values` is empty.
double median(std::span<const double> values);
double mean(std::span<const double> values);

// `position_m` and `rotation_deg` hold one error per frame, in the same order (std::invalid_argument when their
// sizes differ or they are empty).
PoseMetrics pose_metrics(std::span<const double> position_m, std::span<const double> rotation_deg,
                         std::span<const Threshold> thresholds = kStandardThresholds);

// The empirical CDF F(e) = (frames with error ≤ e) / frames as a staircase from (0, 0): for the sorted finite errors
// e₁ ≤ … ≤ eₖ of n frames, the points (0, 0), (e₁, 0), (e₁, 1/n), (e₂, 1/n), (e₂, 2/n), …, (eₖ, k/n) — 2k + 1
// points, ready to draw as one polyline.
struct CdfPoint {
  double error = 0, fraction = 0;
};
std::vector<CdfPoint> cdf_points(std::span<const double> errors);

}  // namespace sppnet::apps
