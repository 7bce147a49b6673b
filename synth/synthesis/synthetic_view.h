#pragma once
// A synthetic view as it is stored: compact references into the map instead of descriptors (a view of ~1 000
// keypoints is ~25 kB here against ~160 kB as a View), rebuilt into a View by SyntheticViewBuilder.
#include <cstdint>
#include <vector>

#include "synth/scene.h"

namespace sppnet::synth {

enum class SynthKeypointKind : uint8_t {
  projected = 0,   // a map point: a = point, b = index in its track of the observation its descriptor comes from
  outlier = 1,     // a random pixel (or one of a cell no map point covers): a, b = view and keypoint whose
                   // descriptor, scale and orientation it copies
  homography = 2,  // a source-image keypoint not in the map, moved by a homography: a, b = view and keypoint
};

struct SynthKeypoint {
  uint32_t a = 0, b = 0;
  float x = 0, y = 0, scale = 0, orientation = 0;  // final geometry (pixel noise already applied)
  SynthKeypointKind kind = SynthKeypointKind::projected;

  bool operator==(const SynthKeypoint&) const = default;
};

struct SyntheticView {
  uint32_t source = 0;          // training view it was perturbed from
  uint32_t candidate = 0;       // k-th candidate of that view
  Pose pose;
  uint64_t seed = 0;            // the candidate's seed: descriptor noise is drawn from it when the view is rebuilt
  bool descriptor_noise = false;
  std::vector<SynthKeypoint> keypoints;

  bool operator==(const SyntheticView&) const = default;
};

}  // namespace sppnet::synth
