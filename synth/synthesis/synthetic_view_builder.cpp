#include "synth/synthesis/synthetic_view_builder.h"

#include <algorithm>
#include <cmath>

#include "synth/synthesis/random.h"

namespace sppnet::synth {

std::vector<std::array<float, 128>> track_descriptor_sigma(const Map& map) {
  std::vector<std::array<float, 128>> out(map.points.size());
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    const MapPoint& p = map.points[i];
    std::array<double, 128> sum{}, sum2{};
    for (const Observation& o : p.track) {
      const auto& d = map.views[o.view].keypoints[o.keypoint].descriptor;
      for (int c = 0; c < 128; ++c) {
        sum[c] += d[c];
        sum2[c] += double(d[c]) * d[c];
      }
    }
    const double n = std::max<std::size_t>(p.track.size(), 1);
    for (int c = 0; c < 128; ++c) {
      const double mean = sum[c] / n;
      out[i][c] = float(std::sqrt(std::max(0.0, sum2[c] / n - mean * mean)));
    }
  }
  return out;
}

SyntheticViewBuilder::SyntheticViewBuilder(const Map& map) : map_(map), sigma_(track_descriptor_sigma(map)) {}

void SyntheticViewBuilder::build(const SyntheticView& s, View& out) const {
  build_geometry(s, out);
  for (std::size_t i = 0; i < s.keypoints.size(); ++i) build_descriptor(s, i, out.keypoints[i]);
}

void SyntheticViewBuilder::build_geometry(const SyntheticView& s, View& out) const {
  const View& source = map_.views[s.source];
  out.name = "synthetic/" + std::to_string(s.source) + "-" + std::to_string(s.candidate);
  out.intrinsics = source.intrinsics;
  out.pose = s.pose;
  out.train = true;
  out.test = false;
  out.synthetic = true;
  out.keypoints.resize(s.keypoints.size());
  for (std::size_t i = 0; i < s.keypoints.size(); ++i) {
    const SynthKeypoint& k = s.keypoints[i];
    Keypoint& kp = out.keypoints[i];
    kp.x = k.x;
    kp.y = k.y;
    kp.scale = k.scale;
    kp.orientation = k.orientation;
  }
}

void SyntheticViewBuilder::build_descriptors(const SyntheticView& s, View& out,
                                             std::span<const int32_t> keypoints) const {
  for (const int32_t i : keypoints) {
    if (i >= 0) build_descriptor(s, std::size_t(i), out.keypoints[std::size_t(i)]);
  }
}

void SyntheticViewBuilder::build_descriptor(const SyntheticView& s, std::size_t i, Keypoint& kp) const {
  const SynthKeypoint& k = s.keypoints[i];
  if (k.kind != SynthKeypointKind::projected) {
    const KeypointRef c = k.copied();
    kp.descriptor = map_.views[c.view].keypoints[c.keypoint].descriptor;
    return;
  }
  const ObservationRef r = k.observation();
  const Observation& o = map_.points[r.point].track[r.track_index];
  kp.descriptor = map_.views[o.view].keypoints[o.keypoint].descriptor;
  if (!s.descriptor_noise) return;
  const std::array<float, 128>& sigma = sigma_[r.point];
  const NormalTable& normal = NormalTable::get();
  SynthRandom rng(mix_seed(s.seed, i));
  for (int c = 0; c < 128; c += 5) {
    uint64_t bits = rng.next();
    for (int j = c; j < std::min(c + 5, 128); ++j, bits >>= 12) {
      // Clamped, then rounded half up by truncation (libm's lroundf was a third of this loop's time).
      const float v = std::clamp(float(kp.descriptor[j]) + sigma[j] * normal[uint32_t(bits)], 0.f, 255.f);
      kp.descriptor[j] = uint8_t(v + 0.5f);
    }
  }
}

}  // namespace sppnet::synth
