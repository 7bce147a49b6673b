#pragma once
// Rebuilds a stored synthetic view into a View the grid encoder reads: descriptors copied from the referenced
// training keypoints, and for projected points Gaussian descriptor noise with the diagonal covariance of the
// point's track (paper §4.2: "Σ determined based on the descriptors in the training data"), drawn from the view's
// seed and the keypoint's index, so a view is rebuilt identically every time.
#include <array>
#include <vector>

#include "synth/scene.h"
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
  const std::vector<std::array<float, 128>>& sigma() const { return sigma_; }

 private:
  const Map& map_;
  std::vector<std::array<float, 128>> sigma_;
};

}  // namespace sppnet::synth
