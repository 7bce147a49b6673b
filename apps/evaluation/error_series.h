#pragma once
// One model's (or the PnP baseline's) errors over a set of views, in the views' order: what a row of eval's table,
// a curve of its CDF plot and a per-frame CSV are made of.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/evaluation/pose_metrics.h"
#include "synth/core/scene.h"

namespace sppnet::apps {

struct ErrorSeries {
  std::string name;
  std::vector<double> position_m, rotation_deg;  // +∞ for a view not localized
  std::vector<Eigen::Vector3d> camera_error_m;   // ĉ − c in the true camera's axes (NaN when not localized)
  PoseMetrics metrics;
};

// The errors of `poses` (nullptr: not localized) against the views' true poses.
ErrorSeries error_series(std::string name, const std::vector<synth::View>& views,
                         std::span<const synth::Pose* const> poses);

}  // namespace sppnet::apps
