#include "synth/synthesis/scale_window.h"

#include <algorithm>
#include <vector>

namespace sppnet::synth {

std::optional<std::pair<double, double>> detector_scale_window(const Map& map) {
  std::vector<double> scales;
  for (const View& v : map.views)
    for (const Keypoint& k : v.keypoints)
      if (k.scale > 0) scales.push_back(k.scale);
  if (scales.empty()) return std::nullopt;
  const auto at = [&](double q) {
    const std::size_t i = std::min(scales.size() - 1, std::size_t(q * double(scales.size())));
    std::nth_element(scales.begin(), scales.begin() + std::ptrdiff_t(i), scales.end());
    return scales[i];
  };
  const double low = at(kDetectorWindowLow), high = at(kDetectorWindowHigh);
  return std::pair{low, std::max(high, low)};
}

}  // namespace sppnet::synth
