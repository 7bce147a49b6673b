#include "apps/evaluation/error_series.h"

#include <cmath>

namespace sppnet::apps {

ErrorSeries error_series(std::string name, const std::vector<synth::View>& views,
                         std::span<const synth::Pose* const> poses) {
  ErrorSeries s{std::move(name), {}, {}, {}, {}};
  for (size_t i = 0; i < views.size(); ++i) {
    const bool failed = poses[i] == nullptr;
    s.position_m.push_back(failed ? INFINITY : synth::position_error(views[i].pose, *poses[i]));
    s.rotation_deg.push_back(failed ? INFINITY : synth::rotation_error_deg(views[i].pose, *poses[i]));
    s.camera_error_m.push_back(failed ? Eigen::Vector3d::Constant(NAN)
                                      : synth::position_error_in_camera(views[i].pose, *poses[i]));
  }
  s.metrics = pose_metrics(s.position_m, s.rotation_deg);
  return s;
}

}  // namespace sppnet::apps
