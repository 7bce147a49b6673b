#pragma once
// Rebuilds a stored synthetic view into a View the grid encoder reads: descriptors copied from the referenced
// training keypoints, and for projected points Gaussian descriptor noise with the diagonal covariance of the
// point's track (paper §4.2: "Σ determined based on the descriptors in the training data"), drawn from the view's
// seed and the keypoint's index, so a view is rebuilt identically every time.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

// Per map point, the per-dimension standard deviation of its track's descriptors (population, over the
// observations; 0 for a dimension all observations agree on).
std::vector<std::array<float, 128>> track_descriptor_sigma(const Map& map);

class SyntheticViewBuilder {
 public:
  // `map` must outlive the builder.
  explicit SyntheticViewBuilder(const Map& map);
  // Thread-safe.
  void build(const SyntheticView& s, View& out) const;
  // build() in two parts, for a trainer that needs the descriptors of only the keypoints its grid encoder keeps
  // (at most one per cell of ~2 000): build_geometry makes everything but the descriptors, which are left
  // unspecified; build_descriptors then makes those of the listed keypoints (negative entries are skipped), each
  // exactly as build() makes it (its noise depends only on the view's seed and the keypoint's index).
  void build_geometry(const SyntheticView& s, View& out) const;
  void build_descriptors(const SyntheticView& s, View& out, std::span<const int32_t> keypoints) const;
  const std::vector<std::array<float, 128>>& sigma() const { return sigma_; }

 private:
  void build_descriptor(const SyntheticView& s, std::size_t i, Keypoint& kp) const;

  const Map& map_;
  std::vector<std::array<float, 128>> sigma_;
};

}  // namespace sppnet::synth
