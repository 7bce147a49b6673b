#pragma once
// Candidate poses around the training poses (paper §4.1).
//
// Outdoor: a ground plane is fitted to the training camera centres (plane_fit.h); each candidate shifts its
// training pose by (a, b) · (e1, e2), the plane's in-plane axes, with a, b uniform in [−shift, shift], and turns
// it about the plane normal by an angle uniform in [−turn, turn] (the camera turns in place: the centre moves only
// by the shift). Indoor: a shift uniform in [−shift, shift] along every world axis and a turn uniform in
// [−turn, turn] about an axis drawn uniformly on the sphere. Intrinsics are the source view's.
//
// Candidate k of training pose p is drawn from its own generator seeded by (seed, p, k), so the candidates do
// not depend on the thread count or on the order in which they are made.
#include <cstdint>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/plane_fit.h"
#include "synth/synthesis/synthesis_options.h"

namespace sppnet::synth {

struct Candidate {
  uint32_t source = 0;   // index of the training view it was drawn from
  uint32_t index = 0;    // k-th of that view's candidates
  Pose pose;
  uint64_t seed = 0;     // the candidate's own seed: every random choice made for it derives from this
};

// The world "up" of a trajectory: the mean of the cameras' up vectors (−y of each camera, image rows grow down).
Eigen::Vector3d mean_camera_up(const std::vector<View>& views);

// The plane the outdoor augmentation shifts along; the inlier threshold is 0.5 m in model units.
Plane ground_plane(const std::vector<View>& views, double metres_per_unit);

// per_pose candidates per training view, view-major. `units_per_metre` converts the shift range.
std::vector<Candidate> augment_poses(const std::vector<View>& views, const AugmentationOptions& options,
                                     double metres_per_unit, uint64_t seed);

// The seed of candidate k of view p (exposed for tests and sharding).
uint64_t candidate_seed(uint64_t seed, uint32_t view, uint32_t k);

}  // namespace sppnet::synth
