#include "synth/sfm/feature_matching.h"

#include <algorithm>
#include <limits>

namespace sppnet::synth::mapping {

DescriptorSet prepare_descriptors(const std::vector<Keypoint>& keypoints) {
  DescriptorSet set;
  set.descriptors.resize(static_cast<Eigen::Index>(keypoints.size()), 128);
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    for (int d = 0; d < 128; ++d) set.descriptors(static_cast<Eigen::Index>(i), d) = keypoints[i].descriptor[d];
  }
  set.squared_norms = set.descriptors.rowwise().squaredNorm();
  return set;
}

std::vector<FeatureMatch> match_descriptors(const DescriptorSet& first, const DescriptorSet& second,
                                            const MatchingOptions& options) {
  const Eigen::Index na = first.descriptors.rows(), nb = second.descriptors.rows();
  std::vector<FeatureMatch> out;
  if (na == 0 || nb < 2) return out;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Per keypoint of `first`: best and second-best squared distance and the best's index.
  std::vector<float> best(na, kInf), second_best(na, kInf);
  std::vector<uint32_t> best_index(na, 0);
  // Per keypoint of `second`: its nearest keypoint of `first`, for the mutual check.
  std::vector<float> reverse_best(nb, kInf);
  std::vector<uint32_t> reverse_index(nb, 0);

  // Blocks of rows keep the distance matrix small whatever the keypoint counts (8192² floats would be 256 MB).
  constexpr Eigen::Index kBlock = 256;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dots(std::min(kBlock, na), nb);
  for (Eigen::Index r0 = 0; r0 < na; r0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, na - r0);
    dots.resize(rows, nb);
    dots.noalias() = first.descriptors.middleRows(r0, rows) * second.descriptors.transpose();
    for (Eigen::Index r = 0; r < rows; ++r) {
      const Eigen::Index i = r0 + r;
      const float ni = first.squared_norms[i];
      const float* row = dots.row(r).data();
      float b1 = kInf, b2 = kInf;
      uint32_t j1 = 0;
      for (Eigen::Index j = 0; j < nb; ++j) {
        const float d = ni + second.squared_norms[j] - 2 * row[j];
        if (d < b1) {
          b2 = b1;
          b1 = d;
          j1 = static_cast<uint32_t>(j);
        } else if (d < b2) {
          b2 = d;
        }
        if (d < reverse_best[j]) {  // rows arrive in increasing order, so ties keep the lower index
          reverse_best[j] = d;
          reverse_index[j] = static_cast<uint32_t>(i);
        }
      }
      best[i] = b1;
      second_best[i] = b2;
      best_index[i] = j1;
    }
  }
  const double ratio2 = options.ratio * options.ratio;
  for (Eigen::Index i = 0; i < na; ++i) {
    // Squared distances: d1 < ratio²·d2 is ‖·‖₁ < ratio·‖·‖₂.
    if (!(static_cast<double>(std::max(best[i], 0.f)) < ratio2 * std::max(second_best[i], 0.f))) continue;
    const uint32_t j = best_index[i];
    if (options.mutual && reverse_index[j] != static_cast<uint32_t>(i)) continue;
    out.push_back({static_cast<uint32_t>(i), j});
  }
  return out;
}

}  // namespace sppnet::synth::mapping
