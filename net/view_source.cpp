#include "net/view_source.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sppnet::net {

std::size_t real_repeats_for_share(double share, std::size_t real, std::size_t synthetic) {
  if (!(share >= 0 && share < 1)) {
    // train checks its --real-share before it reads a workspace; this guards other callers.
    throw std::invalid_argument("real views' share: expected a share in [0, 1), found " + std::to_string(share));
  }
  if (real == 0 || synthetic == 0 || share == 0) return 1;
  const double repeats = std::round(share * double(synthetic) / ((1 - share) * double(real)));
  return std::size_t(std::max(1.0, repeats));
}

}  // namespace sppnet::net
