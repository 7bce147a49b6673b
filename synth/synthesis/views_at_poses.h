#pragma once
// Synthetic views at given views' poses: synth's steps 3–7 (synthesizer.h: pruning, projection with occlusion,
// spread, realism) for each pose, with the nearest training view as the source, rebuilt into Views the grid
// encoder reads. Made for `eval --views synthetic-test`: a model's error on the test poses' synthetic views next to
// its error on their real images separates what the synthetic domain costs from what the fit costs.
#include <array>
#include <cstdint>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/synthesis_options.h"

namespace sppnet::synth {

struct ViewsAtPoses {
  std::vector<View> views;           // in the order of the poses asked for, those kept; named after their view
  std::vector<std::size_t> rejected; // indexes of the views whose pose the pruning or the spread test rejected
  // Per view, how many of its keypoints are of each kind, in the order they stand in it: projected map points,
  // random outliers, homography-moved keypoints, then the fill of uncovered cells (an outlier kind when stored).
  std::vector<std::array<uint32_t, 4>> kind_counts;
};

// The source of view i is the training view of the same intrinsics whose centre is nearest (any training view
// when none shares them): its intrinsics are the synthetic view's. Random choices derive from options.seed and the
// view's name, so a pose's view does not depend on the others asked for. Throws std::invalid_argument as
// synthesize_views does for a map that cannot be synthesised from.
ViewsAtPoses synthesize_at_poses(const Map& map, const std::vector<View>& at, const SynthesisOptions& options);

}  // namespace sppnet::synth
