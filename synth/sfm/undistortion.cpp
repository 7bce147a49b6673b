#include "synth/sfm/undistortion.h"

namespace sppnet::synth::mapping {

Eigen::Vector2d normalised_point(const Intrinsics& K, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d distorted((pixel.x() - K.cx) / K.fx, (pixel.y() - K.cy) / K.fy);
  if (K.k1 == 0 && K.k2 == 0) return distorted;
  Eigen::Vector2d u = distorted;
  for (int i = 0; i < 20; ++i) {
    const double r2 = u.squaredNorm();
    u = distorted / (1 + K.k1 * r2 + K.k2 * r2 * r2);
  }
  return u;
}

Eigen::Vector2d undistorted_pixel(const Intrinsics& K, const Eigen::Vector2d& pixel) {
  if (K.k1 == 0 && K.k2 == 0) return pixel;
  const Eigen::Vector2d u = normalised_point(K, pixel);
  return {K.fx * u.x() + K.cx, K.fy * u.y() + K.cy};
}

}  // namespace sppnet::synth::mapping
