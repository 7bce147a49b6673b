#include "synth/sfm/known_pose_mapper.h"

#include <algorithm>
#include <chrono>

#include "synth/core/clock.h"
#include "synth/core/parallel_for.h"
#include "synth/sfm/tracks.h"
#include "synth/sfm/undistortion.h"

namespace sppnet::synth::mapping {

namespace {

std::vector<PairMatches> match_pairs(const std::vector<View>& views, const std::vector<ImagePair>& pairs,
                                     const MapperOptions& options, MapperCounts& counts,
                                     const MapperProgress& progress) {
  // Float descriptors are made per pair, not kept per view: 8192 keypoints are 4 MB a view as floats, and the
  // conversion costs nothing next to the pair's distance product.
  std::vector<std::vector<Eigen::Vector2d>> pixels(views.size());
  parallel_for(views.size(), options.threads, [&](std::size_t v) {
    pixels[v].reserve(views[v].keypoints.size());
    for (const Keypoint& k : views[v].keypoints) {
      pixels[v].push_back(undistorted_pixel(views[v].intrinsics, {k.x, k.y}));
    }
  });

  std::vector<PairMatches> out(pairs.size());
  std::vector<std::size_t> putative(pairs.size(), 0);
  parallel_for(
      pairs.size(), options.threads,
      [&](std::size_t i) {
        const ImagePair p = pairs[i];
        const std::vector<FeatureMatch> candidates = match_descriptors(
            prepare_descriptors(views[p.a].keypoints), prepare_descriptors(views[p.b].keypoints), options.matching);
        putative[i] = candidates.size();
        const Eigen::Matrix3d F =
            fundamental_matrix(views[p.a].intrinsics, views[p.a].pose, views[p.b].intrinsics, views[p.b].pose);
        out[i] = {p, verify_epipolar(candidates, pixels[p.a], pixels[p.b], F, options.epipolar_px)};
      },
      progress);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    counts.putative_matches += putative[i];
    counts.verified_matches += out[i].matches.size();
  }
  return out;
}

}  // namespace

void summarise_points(std::size_t points, std::vector<double>& errors, MapperCounts& counts) {
  counts.points = points;
  counts.observations = errors.size();
  counts.mean_track_length = points ? double(counts.observations) / double(points) : 0;
  if (!errors.empty()) {
    const auto mid = errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2);
    std::nth_element(errors.begin(), mid, errors.end());
    counts.median_reprojection_px = *mid;
  }
}

Map map_known_poses(std::vector<View> views, const MapperOptions& options, MapperCounts* counts_out,
                    const MapperProgress& matching_progress) {
  MapperCounts counts;
  std::vector<Pose> poses;
  poses.reserve(views.size());
  for (const View& v : views) poses.push_back(v.pose);
  const std::vector<ImagePair> pairs = select_pairs(poses, options.pairs);
  counts.pairs = pairs.size();

  const Clock::time_point start = Clock::now();
  const std::vector<PairMatches> matches = match_pairs(views, pairs, options, counts, matching_progress);
  const Clock::time_point matched = Clock::now();
  std::vector<std::size_t> sizes;
  sizes.reserve(views.size());
  for (const View& v : views) sizes.push_back(v.keypoints.size());
  TrackCounts track_counts;
  const std::vector<std::vector<Observation>> tracks = build_tracks(sizes, matches, &track_counts);
  counts.tracks = track_counts.tracks;
  counts.inconsistent_tracks = track_counts.inconsistent;

  std::vector<TriangulationResult> results(tracks.size());
  parallel_for(tracks.size(), options.threads,
               [&](std::size_t t) { results[t] = triangulate_track(views, tracks[t], options.triangulation); });

  counts.matching_seconds = std::chrono::duration<double>(matched - start).count();
  counts.triangulation_seconds = seconds_since(matched);

  Map map;
  std::vector<double> errors;
  for (TriangulationResult& r : results) {
    if (!r.point) {
      ++(r.failure == TriangulationFailure::small_angle ? counts.rejected_small_angle : counts.rejected_few_views);
      continue;
    }
    errors.insert(errors.end(), r.point->reprojection_px.begin(), r.point->reprojection_px.end());
    MapPoint p;
    p.xyz = r.point->xyz;
    p.track = std::move(r.point->track);
    map.points.push_back(std::move(p));
  }
  summarise_points(map.points.size(), errors, counts);
  map.views = std::move(views);
  if (counts_out) *counts_out = counts;
  return map;
}

}  // namespace sppnet::synth::mapping
