#include "synth/sfm/undistortion.h"

namespace sppnet::synth::mapping {

Eigen::Vector2d undistorted_pixel(const Intrinsics& K, const Eigen::Vector2d& pixel) {
  if (K.k1 == 0 && K.k2 == 0) return pixel;
  const Eigen::Vector2d u = normalised_point(K, pixel);
  return {K.fx * u.x() + K.cx, K.fy * u.y() + K.cy};
}

}  // namespace sppnet::synth::mapping
