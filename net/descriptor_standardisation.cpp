#include "net/descriptor_standardisation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "net/grid_encoder.h"

namespace sppnet::net {

namespace {
constexpr std::size_t kChannels = 128;
}  // namespace

void DescriptorStandardisation::apply(float* rows, const int32_t* chosen, std::size_t cells) const {
  if (!enabled()) return;
  std::vector<float> inv(kChannels);
  for (std::size_t d = 0; d < kChannels; ++d) inv[d] = 1.0f / std[d];
  for (std::size_t c = 0; c < cells; ++c) {
    if (chosen[c] < 0) continue;
    float* x = rows + c * kEncodedLd + kChDescriptor;
    for (std::size_t d = 0; d < kChannels; ++d) x[d] = (x[d] - mean[d]) * inv[d];
  }
}

void DescriptorStandardisation::validate() const {
  if (mean.empty() && std.empty()) return;
  if (mean.size() != kChannels || std.size() != kChannels)
    throw std::invalid_argument("descriptor standardisation: expected 128 means and 128 deviations, found " +
                                std::to_string(mean.size()) + " and " + std::to_string(std.size()));
  for (std::size_t d = 0; d < kChannels; ++d) {
    if (!std::isfinite(mean[d]) || !std::isfinite(std[d]) || !(std[d] > 0))
      throw std::invalid_argument("descriptor standardisation: channel " + std::to_string(d) +
                                  " has mean " + std::to_string(mean[d]) + " and deviation " +
                                  std::to_string(std[d]) + ", expected a finite mean and a positive deviation");
  }
}

DescriptorStandardisation fit_descriptor_standardisation(const std::vector<synth::View>& views) {
  std::vector<double> sum(kChannels, 0.0), squares(kChannels, 0.0);
  std::size_t n = 0;
  for (const synth::View& v : views) {
    for (const synth::Keypoint& k : v.keypoints) {
      for (std::size_t d = 0; d < kChannels; ++d) {
        const double x = double(k.descriptor[d]) / 255.0;
        sum[d] += x;
        squares[d] += x * x;
      }
      ++n;
    }
  }
  if (n == 0) throw std::invalid_argument("descriptor standardisation: expected training keypoints, found none");
  DescriptorStandardisation s;
  s.mean.resize(kChannels);
  s.std.resize(kChannels);
  for (std::size_t d = 0; d < kChannels; ++d) {
    const double m = sum[d] / double(n);
    const double var = std::max(0.0, squares[d] / double(n) - m * m);
    s.mean[d] = float(m);
    s.std[d] = float(std::max(std::sqrt(var), 1.0 / 255.0));
  }
  return s;
}

std::string describe_standardisation(const DescriptorStandardisation& s) {
  if (!s.enabled()) return "off";
  double m = 0, sd = 0;
  for (std::size_t d = 0; d < s.mean.size(); ++d) m += s.mean[d], sd += s.std[d];
  char buf[96];
  std::snprintf(buf, sizeof buf, "mean %.3g, std %.3g (averages over its %zu channels)", m / double(s.mean.size()),
                sd / double(s.std.size()), s.mean.size());
  return buf;
}

}  // namespace sppnet::net
