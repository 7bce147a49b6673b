#include "synth/io/map_split.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace sppnet::synth {

TrainTestSplit split_train_test(const Map& map, SplitCounts* counts) {
  constexpr uint32_t kNotTrain = std::numeric_limits<uint32_t>::max();
  SplitCounts n;
  TrainTestSplit out;
  std::vector<uint32_t> train_index(map.views.size(), kNotTrain);
  for (std::size_t i = 0; i < map.views.size(); ++i) {
    const View& v = map.views[i];
    if (v.train && v.test) throw std::invalid_argument("view " + v.name + " is marked both train and test");
    if (v.train) {
      train_index[i] = static_cast<uint32_t>(out.train.views.size());
      out.train.views.push_back(v);
    } else if (v.test) {
      out.test.push_back(v);
    } else {
      ++n.unused_views;
    }
  }

  std::vector<uint32_t> seen_views;
  for (const MapPoint& p : map.points) {
    MapPoint kept;
    kept.xyz = p.xyz;
    kept.rgb = p.rgb;
    for (const Observation& o : p.track) {
      const uint32_t t = o.view < train_index.size() ? train_index[o.view] : kNotTrain;
      if (t != kNotTrain) {
        kept.track.push_back(Observation{t, o.keypoint});
      } else if (o.view < map.views.size() && map.views[o.view].test) {
        ++n.test_observations_dropped;
      } else {
        ++n.unused_observations_dropped;
      }
    }
    // Distinct views, not observations: two measurements in one image do not triangulate anything.
    seen_views.clear();
    for (const Observation& o : kept.track) seen_views.push_back(o.view);
    std::sort(seen_views.begin(), seen_views.end());
    const auto distinct = std::unique(seen_views.begin(), seen_views.end()) - seen_views.begin();
    if (distinct < 2) {
      ++n.points_dropped;
      continue;
    }
    out.train.points.push_back(std::move(kept));
  }
  n.points_kept = out.train.points.size();
  if (counts) *counts = n;
  return out;
}

}  // namespace sppnet::synth
