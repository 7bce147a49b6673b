#include "apps/evaluation/map_matched_keypoints.h"

#include <opencv2/core.hpp>

namespace sppnet::apps {

MatchedKeypoints keep_map_matched_keypoints(const MapMatcher& matcher, std::span<const synth::View> views) {
  MatchedKeypoints out;
  out.views.assign(views.begin(), views.end());
  cv::parallel_for_(cv::Range(0, int(views.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      synth::View& v = out.views[std::size_t(i)];
      std::vector<bool> matched(v.keypoints.size(), false);
      for (const DescriptorMatch& m : matcher.match(v)) matched[m.keypoint] = true;
      std::vector<synth::Keypoint> kept;
      for (std::size_t k = 0; k < v.keypoints.size(); ++k)
        if (matched[k]) kept.push_back(v.keypoints[k]);
      v.keypoints = std::move(kept);
    }
  });
  for (std::size_t i = 0; i < views.size(); ++i) {
    out.keypoints += views[i].keypoints.size();
    out.kept += out.views[i].keypoints.size();
  }
  return out;
}

}  // namespace sppnet::apps
