#pragma once
// Standardised descriptors (not in the paper; `train --standardise-descriptors`). The grid encoder writes each
// SIFT byte as d/255: all 128 channels positive, with a common mean of ~0.1 and per-channel means from 0.05 to
// 0.36, against in-cell positions and orientations spread over [0, 1] and [−1, 1]. The first 1×1 convolution sees
// these raw (batch norm comes after its ReLU), and on the demo courtyard a model trained on them generalises
// heading poorly off its training path. With the option, each descriptor channel of a filled cell becomes
// (d/255 − mean_i) / std_i, the statistics taken over every keypoint of the real training views; the checkpoint
// keeps them and prediction applies them. Empty cells stay all-zero rows: the network's "nothing here".
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::net {

struct DescriptorStandardisation {
  std::vector<float> mean, std;  // 128 each, of d/255; both empty: off (the paper's encoding)

  bool enabled() const { return !mean.empty(); }
  // Rewrites the descriptor channels of every row whose `chosen` entry is ≥ 0 (rows of the grid encoder's layout,
  // kEncodedLd apart); nothing when off.
  void apply(float* rows, const int32_t* chosen, std::size_t cells) const;
  // Throws std::invalid_argument naming what is wrong: sizes other than 0 or 128, a non-finite mean, or a std
  // that is not finite and positive.
  void validate() const;
  bool operator==(const DescriptorStandardisation&) const = default;
};

// Mean and standard deviation of each descriptor channel over every keypoint of `views`. A channel with (almost)
// no spread gets std 1/255 (one descriptor step), so a constant channel is centred, not blown up. Throws
// std::invalid_argument when the views hold no keypoint.
DescriptorStandardisation fit_descriptor_standardisation(const std::vector<synth::View>& views);

// "off", or "mean 0.109, std 0.140 (averages over its 128 channels)" for messages.
std::string describe_standardisation(const DescriptorStandardisation& s);

}  // namespace sppnet::net
