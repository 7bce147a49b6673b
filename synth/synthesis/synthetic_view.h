#pragma once
// A synthetic view as it is stored: compact references into the map instead of descriptors (a view of ~1 000
// keypoints is ~25 kB here against ~160 kB as a View), rebuilt into a View by SyntheticViewBuilder.
#include <cstdint>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth {

enum class SynthKeypointKind : uint8_t {
  projected = 0,   // a map point, its descriptor from one of the point's observations
  outlier = 1,     // a random pixel (or one of a cell no map point covers) copying a training keypoint's
                   // descriptor, scale and orientation
  homography = 2,  // a source-image keypoint not in the map, moved by a homography
};

// A map point's observation: the point and the index in its track.
struct ObservationRef {
  uint32_t point = 0, track_index = 0;
};

// A training keypoint: the view and the keypoint's index in it.
struct KeypointRef {
  uint32_t view = 0, keypoint = 0;
};

// One keypoint of a synthetic view. What it copies depends on its kind, and is read and set by the names of
// that kind: `observation()` for a projected keypoint, `copied()` for an outlier or a homography keypoint. Either
// is the same two words in synth.views (`stored_reference`).
struct SynthKeypoint {
  float x = 0, y = 0, scale = 0, orientation = 0;  // final geometry (pixel noise already applied)
  SynthKeypointKind kind = SynthKeypointKind::projected;

  ObservationRef observation() const { return {first_, second_}; }  // kind == projected
  KeypointRef copied() const { return {first_, second_}; }          // kind == outlier or homography
  void set_observation(ObservationRef r) {
    kind = SynthKeypointKind::projected;
    first_ = r.point;
    second_ = r.track_index;
  }
  void set_copied(SynthKeypointKind k, KeypointRef r) {
    kind = k;
    first_ = r.view;
    second_ = r.keypoint;
  }

  // The reference's two words as synth.views stores them, whatever the kind.
  uint32_t stored_reference(int word) const { return word == 0 ? first_ : second_; }
  void set_stored_reference(uint32_t first, uint32_t second) {
    first_ = first;
    second_ = second;
  }

  bool operator==(const SynthKeypoint&) const = default;

 private:
  uint32_t first_ = 0, second_ = 0;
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
