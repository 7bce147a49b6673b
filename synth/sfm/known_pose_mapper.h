#pragma once
// A map (3D points and their observations) from training views whose poses and cameras are known and whose
// keypoints carry SIFT descriptors: select pairs by position and viewing direction, match descriptors, keep the
// matches the known epipolar geometry allows, chain them into tracks and triangulate each track.
// Nothing is estimated but the points, so the map is in the poses' frame and scale.
#include <cstddef>
#include <functional>
#include <vector>

#include "synth/sfm/epipolar_verification.h"
#include "synth/sfm/feature_matching.h"
#include "synth/sfm/pair_selection.h"
#include "synth/sfm/triangulation.h"
#include "synth/core/scene.h"

namespace sppnet::synth::mapping {

struct MapperOptions {
  PairSelectionOptions pairs;
  MatchingOptions matching;
  double epipolar_px = kEpipolarThresholdPx;
  TriangulationOptions triangulation;
  int threads = 0;  // pairs matched at once; 0: one per hardware thread
};

struct MapperCounts {
  std::size_t pairs = 0;
  std::size_t putative_matches = 0, verified_matches = 0;
  std::size_t tracks = 0, inconsistent_tracks = 0;
  std::size_t points = 0, observations = 0;
  std::size_t rejected_few_views = 0, rejected_small_angle = 0;  // tracks that gave no point
  double mean_track_length = 0;       // observations per point
  double median_reprojection_px = 0;  // over every kept observation
  double matching_seconds = 0, triangulation_seconds = 0;  // wall time (tracks count as triangulation)
};

// Fills points, observations, mean track length and the median of `errors` (one reprojection error per kept
// observation, reordered) into `counts`.
void summarise_points(std::size_t points, std::vector<double>& errors, MapperCounts& counts);

// Called with (done, total) as pairs are matched; calls are serialised.
using MapperProgress = std::function<void(std::size_t done, std::size_t total)>;

// Map::views are `views` unchanged; each point's track indexes them and holds ≥ min_views observations. Points
// carry no colour (rgb zero): that needs the images, which the caller has.
Map map_known_poses(std::vector<View> views, const MapperOptions& options = {}, MapperCounts* counts = nullptr,
                    const MapperProgress& matching_progress = {});

}  // namespace sppnet::synth::mapping
