#pragma once
// What makes a synthetic view look like a real one to the network (paper §4.2): pixel noise on the projected
// points, random outliers, and the source image's keypoints that are not in the map moved by a homography.
// Descriptor noise is not here: it is drawn when a stored view is rebuilt (synthetic_view_builder.h).
#include <cstdint>
#include <span>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/map_visibility.h"
#include "synth/synthesis/random.h"
#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

// Per training view, the indices of its keypoints that belong to no map point (the "outlier keypoints from the
// training images, not utilized for SfM reconstruction").
std::vector<std::vector<uint32_t>> unmatched_keypoints(const Map& map);

// The outlier fraction that gives a synthetic view the training images' share of keypoints outside the map: half
// the training keypoints in no track per keypoint in one, as the random outliers and as many homography-moved
// keypoints each add that fraction of the projected points. 0 for a map without tracked keypoints.
double outlier_fraction_of_training(const Map& map);

// The random outliers' fraction `o` asks for: outlier_fraction, or the training images' with
// outlier_fraction_from_training.
double outlier_fraction_for(const RealismOptions& o, const Map& map);

// Gaussian noise of standard deviation sigma on both coordinates; keypoints pushed out of the image are dropped.
void add_pixel_noise(std::vector<SynthKeypoint>& kps, const Intrinsics& K, double sigma, SynthRandom& rng);

// A training keypoint: its view and its index there.
// Every training keypoint of `unmatched` (unmatched_keypoints(map)) in one list, view by view.
std::vector<KeypointRef> keypoint_pool(const std::vector<std::vector<uint32_t>>& unmatched);

// `count` keypoints at uniformly random pixels, each copying the descriptor, scale and orientation of a random
// observation of a uniformly random map point (the paper's), or, with a non-empty `pool`, of a uniformly random
// keypoint of the pool.
void add_random_outliers(std::vector<SynthKeypoint>& kps, uint32_t count, const Intrinsics& K, const Map& map,
                         SynthRandom& rng, std::span<const KeypointRef> pool = {});

// Keypoints where the map projects nothing (not in the paper). A camera off the training path sees surfaces no
// training image saw (from further back: the upper façades and the near ground), and a real image is textured
// there, while a synthetic view is empty. For every cell of a `grid`×`grid` division of the image that holds no
// projected point, as many keypoints as the covered cells hold on average, at uniformly random pixels of the cell,
// each copying a uniformly random keypoint of `pool` (a map point's observation when the pool is empty). With
// `at_pool_keypoints`, only the uncovered cells where pool keypoints lie (in their own image, the same cell) get
// any: up to that many, each at its copied keypoint's own position (nothing with an empty pool).
// Returns how many were added.
uint32_t add_uncovered_keypoints(std::vector<SynthKeypoint>& kps, const std::vector<VisiblePoint>& projected,
                                 uint32_t grid, const Intrinsics& K, const Map& map, SynthRandom& rng,
                                 std::span<const KeypointRef> pool, bool at_pool_keypoints = false);

// Fits a homography (OpenCV, RANSAC, 3 px) from the source view's pixels of the projected points it observes to
// their pixels in the new view; with at least `min_inliers` such shared points, moves `count` of the source's
// unmatched keypoints (drawn at random without replacement) by it and appends those that land in the image, with
// the scale multiplied by the homography's local scale √|det J| and, with `transfer_orientation`, the orientation
// turned as J turns it (else copied). Returns how many were added (0 when skipped).
uint32_t add_homography_keypoints(std::vector<SynthKeypoint>& kps, const std::vector<VisiblePoint>& projected,
                                  uint32_t source, const std::vector<uint32_t>& source_unmatched, uint32_t count,
                                  const Intrinsics& K, const Map& map, uint32_t min_inliers, SynthRandom& rng,
                                  bool transfer_orientation = false);

}  // namespace sppnet::synth
