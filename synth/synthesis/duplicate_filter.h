#pragma once
// Repeated poses (paper §4.1): a candidate within `distance` and `angle` of a training pose or of a candidate kept
// before it is dropped. Poses are hashed into cubes of the distance's size, so each test looks at the 27 cubes
// around the candidate, not at every pose.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth {

class DuplicateFilter {
 public:
  DuplicateFilter(double distance, double angle_deg);
  // Adds `pose` unless it repeats one already added; returns whether it was added.
  bool add_unless_repeat(const Pose& pose);
  void add(const Pose& pose);
  bool repeats(const Pose& pose) const;

 private:
  uint64_t key(int64_t x, int64_t y, int64_t z) const;
  double distance_, cos_half_angle_;
  std::unordered_map<uint64_t, std::vector<Pose>> cells_;
};

}  // namespace sppnet::synth
