#include "synth/sfm/tracks.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sppnet::synth::mapping {

namespace {

// Union–find with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0); }

  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  void join(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

  std::size_t size_of(std::size_t x) { return size_[find(x)]; }

 private:
  std::vector<std::size_t> parent_, size_;
};

}  // namespace

std::vector<std::vector<Observation>> build_tracks(const std::vector<std::size_t>& keypoints_per_view,
                                                   const std::vector<PairMatches>& matches, TrackCounts* counts) {
  std::vector<std::size_t> offset(keypoints_per_view.size() + 1, 0);
  for (std::size_t v = 0; v < keypoints_per_view.size(); ++v) offset[v + 1] = offset[v] + keypoints_per_view[v];
  auto node = [&](uint32_t view, uint32_t keypoint) {
    if (view >= keypoints_per_view.size() || keypoint >= keypoints_per_view[view]) {
      throw std::out_of_range("match names keypoint " + std::to_string(keypoint) + " of view " + std::to_string(view) +
                              ", which does not exist");
    }
    return offset[view] + keypoint;
  };

  DisjointSets sets(offset.back());
  for (const PairMatches& pm : matches) {
    for (const FeatureMatch& m : pm.matches) sets.join(node(pm.pair.a, m.a), node(pm.pair.b, m.b));
  }

  // Nodes in increasing order are grouped by root: each track's observations come sorted by (view, keypoint),
  // and tracks are numbered in the order their first node appears.
  std::vector<long> track_of_root(offset.back(), -1);
  std::vector<std::vector<Observation>> groups;
  for (uint32_t v = 0; v < keypoints_per_view.size(); ++v) {
    for (uint32_t k = 0; k < keypoints_per_view[v]; ++k) {
      const std::size_t n = offset[v] + k;
      if (sets.size_of(n) < 2) continue;
      const std::size_t root = sets.find(n);
      if (track_of_root[root] < 0) {
        track_of_root[root] = static_cast<long>(groups.size());
        groups.emplace_back();
      }
      groups[static_cast<std::size_t>(track_of_root[root])].push_back({v, k});
    }
  }

  std::vector<std::vector<Observation>> tracks;
  TrackCounts c;
  for (std::vector<Observation>& g : groups) {
    const bool repeats_a_view =
        std::adjacent_find(g.begin(), g.end(), [](const Observation& x, const Observation& y) {
          return x.view == y.view;
        }) != g.end();
    if (repeats_a_view) {
      ++c.inconsistent;
      continue;
    }
    tracks.push_back(std::move(g));
  }
  c.tracks = tracks.size();
  if (counts) *counts = c;
  return tracks;
}

}  // namespace sppnet::synth::mapping
