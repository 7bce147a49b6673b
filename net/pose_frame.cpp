#include "net/pose_frame.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "net/parameters.h"

namespace sppnet::net {

PoseFrame fit_pose_frame(const ViewSource& views, std::size_t count) {
  const std::size_t n = count == 0 || count > views.size() ? views.size() : count;
  if (n == 0) throw std::invalid_argument("pose frame: expected training views to fit it to, found none");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) sum += views.pose(i).c;
  PoseFrame f;
  f.centre = sum / double(n);
  if (!f.centre.allFinite()) throw std::invalid_argument("pose frame: a training camera centre is not finite");
  double squares = 0;
  for (std::size_t i = 0; i < n; ++i) squares += (views.pose(i).c - f.centre).squaredNorm();
  const double rms = std::sqrt(squares / double(n));
  // Coinciding cameras have no spread to scale by; 1e-9 of the centre's magnitude is float noise, not a spread.
  f.scale = rms > 1e-9 * std::max(1.0, f.centre.norm()) ? rms : 1.0;
  return f;
}

void fold_pose_frame(const ModelConfig& config, std::vector<float>& params, const PoseFrame& frame) {
  const ParameterLayout layout(config);
  if (params.size() != layout.floats) {
    throw std::invalid_argument("pose frame: expected " + std::to_string(layout.floats) + " parameters, found " +
                                std::to_string(params.size()));
  }
  const LayerParams& out = layout.layer("pose_t");
  for (int r = 0; r < out.shape.out; ++r) {
    float* w = &params[out.weight + size_t(r) * out.ld_in];
    for (int k = 0; k < out.shape.in; ++k) w[k] = float(double(w[k]) * frame.scale);
    float& b = params[out.bias + size_t(r)];
    b = float(double(b) * frame.scale + frame.centre[r]);
  }
}

float position_log_variance_in_frame(float world_log_variance, const PoseFrame& frame) {
  return float(double(world_log_variance) - std::log(frame.scale));
}

std::string describe_frame(const PoseFrame& f) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "centre (%.6g, %.6g, %.6g), scale %.6g", f.centre.x(), f.centre.y(), f.centre.z(),
                f.scale);
  return buf;
}

}  // namespace sppnet::net
