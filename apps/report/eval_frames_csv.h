#pragma once
// The per-frame CSVs `sppnet eval` writes: one line per view with its true and estimated pose, both errors and the
// position error in the true camera's axes; a model's adds the filled grid cells, the PnP baseline's whether the
// view was localized and its matches and inliers. Numbers read back exactly (apps/report/text_report.h).
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/evaluation/pnp_baseline.h"
#include "net/predictor.h"
#include "synth/core/scene.h"

namespace sppnet::apps {

// Per view, in the views' order: errors, and ĉ − c in the true camera's axes (NaN when not localized).
struct FrameErrors {
  std::span<const double> position_m, rotation_deg;
  std::span<const Eigen::Vector3d> camera_m;
};

std::string model_frames_csv(const std::vector<synth::View>& views, const std::vector<net::Prediction>& predictions,
                             const FrameErrors& errors);
// Estimated-pose fields are empty, and errors inf, for a view not localized.
std::string baseline_frames_csv(const std::vector<synth::View>& views, const std::vector<PnpLocalization>& results,
                                const FrameErrors& errors);

}  // namespace sppnet::apps
