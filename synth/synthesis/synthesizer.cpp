#include "synth/synthesis/synthesizer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "synth/synthesis/duplicate_filter.h"
#include "synth/synthesis/map_visibility.h"
#include "synth/core/clock.h"
#include "synth/core/parallel_for.h"
#include "synth/synthesis/point_index.h"
#include "synth/synthesis/pose_augmentation.h"
#include "synth/synthesis/realism.h"
#include "synth/synthesis/surface_proxy.h"
#include "synth/synthesis/surface_transfer.h"

namespace sppnet::synth {

std::string SynthesisSummary::json() const {
  const double views = kept ? double(kept) : 1.0;
  nlohmann::json j = {
      {"candidates", candidates},
      {"removed", {{"duplicate", removed_duplicate}, {"near_cloud", removed_near_cloud}, {"inside", removed_inside},
                   {"spread", removed_spread}}},
      {"views", kept},
      {"keypoints_per_view",
       {{"mean", double(projected + outliers + homography + uncovered) / views}, {"min", min_keypoints}, {"max", max_keypoints}}},
      {"projected_per_view", double(projected) / views},
      {"outliers_per_view", double(outliers) / views},
      {"homography_per_view", double(homography) / views},
      {"homography_views", homography_views},
      {"uncovered_per_view", double(uncovered) / views},
      {"outlier_fraction", outlier_fraction},
      {"occluded_points", occluded},
      {"seconds", seconds}};
  return j.dump();
}

SynthesisSummary SynthesisSummary::merged(const std::vector<SynthesisSummary>& shards) {
  SynthesisSummary m;
  if (shards.empty()) return m;
  m.candidates = shards[0].candidates;
  m.removed_duplicate = shards[0].removed_duplicate;
  m.outlier_fraction = shards[0].outlier_fraction;
  m.min_keypoints = UINT64_MAX;
  for (const SynthesisSummary& s : shards) {
    m.removed_near_cloud += s.removed_near_cloud, m.removed_inside += s.removed_inside;
    m.removed_spread += s.removed_spread, m.kept += s.kept;
    m.projected += s.projected, m.outliers += s.outliers, m.homography += s.homography;
    m.uncovered += s.uncovered;
    m.occluded += s.occluded, m.homography_views += s.homography_views;
    if (s.kept) m.min_keypoints = std::min(m.min_keypoints, s.min_keypoints);
    m.max_keypoints = std::max(m.max_keypoints, s.max_keypoints);
    m.seconds = std::max(m.seconds, s.seconds);
  }
  if (!m.kept) m.min_keypoints = 0;
  return m;
}

void check_synthesis_input(const Map& map) {
  if (map.views.empty()) throw std::invalid_argument("synth: expected training views in the map, found none");
  if (map.points.empty()) throw std::invalid_argument("synth: expected map points, found none");
  bool described = false, scaled = false;
  for (const MapPoint& p : map.points) {
    for (const Observation& o : p.track) {
      const Keypoint& k = map.views[o.view].keypoints[o.keypoint];
      described = described || std::any_of(k.descriptor.begin(), k.descriptor.end(), [](uint8_t b) { return b; });
      scaled = scaled || k.scale > 0;
    }
    if (described && scaled) return;
  }
  if (!described)
    throw std::invalid_argument("synth: expected map observations with SIFT descriptors, found none (a workspace "
                                "imported without images?)");
  throw std::invalid_argument("synth: expected map observations with SIFT scales, found none (the relative-scale "
                              "criterion needs them)");
}

struct PreparedMap {
  PreparedMap(const Map& map, const SynthesisOptions& o)
      : index([&] {
          std::vector<Eigen::Vector3f> pts;
          pts.reserve(map.points.size());
          for (const MapPoint& p : map.points) pts.push_back(p.xyz.cast<float>());
          return pts;
        }()),
        visibility(map, o.selection),
        unmatched(unmatched_keypoints(map)),
        outlier_fraction(outlier_fraction_for(o.realism, map)) {
    if (o.occlusion.enabled) proxy = std::make_unique<SurfaceProxy>(build_discs(map, index, o.occlusion));
    if (o.realism.outliers && o.realism.unmatched_through_surfaces) surface = surface_points(map, unmatched);
    if (o.realism.unmatched_outlier_descriptors || o.realism.uncovered_grid) unmatched_pool = keypoint_pool(unmatched);
    if (o.realism.unmatched_outlier_descriptors) outlier_pool = unmatched_pool;
    std::size_t first = 0;
    for (const auto& u : unmatched) first_unmatched.push_back(std::exchange(first, first + u.size()));
  }
  // The unmatched keypoints the uncovered cells of a view made from `source` copy (realism.uncovered_from_source).
  std::span<const KeypointRef> fill_pool(uint32_t source, const RealismOptions& r) const {
    if (!r.uncovered_from_source || unmatched[source].empty()) return unmatched_pool;
    // keypoint_pool lists the views in order, so a view's unmatched keypoints are one run of the pool.
    return std::span<const KeypointRef>(unmatched_pool).subspan(first_unmatched[source], unmatched[source].size());
  }
  PointIndex index;
  MapVisibility visibility;
  std::unique_ptr<SurfaceProxy> proxy;
  std::vector<std::vector<uint32_t>> unmatched;
  std::vector<std::vector<SurfacePoint>> surface;  // per view, its unmatched keypoints placed on their surface
  std::vector<KeypointRef> unmatched_pool;  // every training keypoint in no track, when an option needs them
  std::vector<KeypointRef> outlier_pool;  // empty: outliers copy map points' observations (the paper's)
  std::vector<std::size_t> first_unmatched;  // per view, its first keypoint in unmatched_pool
  double outlier_fraction;                // random outliers per projected point
};

namespace {

// More than `limit` map points inside the frustum and within `radius` of the centre.
bool near_cloud(const PreparedMap& p, const Map& map, const Intrinsics& K, const Pose& pose, double radius,
                uint32_t limit) {
  uint32_t count = 0;
  p.index.for_each_within(pose.c.cast<float>(), float(radius), [&](uint32_t i) {
    if (MapVisibility::in_frustum(K, pose, map.points[i].xyz)) ++count;
    return count <= limit;
  });
  return count > limit;
}

uint32_t filled_bins(const std::vector<VisiblePoint>& pts, const Intrinsics& K, uint32_t bins) {
  const std::vector<uint32_t> count = points_per_cell(pts, K, bins);
  return uint32_t(std::count_if(count.begin(), count.end(), [](uint32_t n) { return n > 0; }));
}

}  // namespace

Synthesizer::Synthesizer(const Map& map, const SynthesisOptions& options)
    : map_(map), opt_(options), prepared_(std::make_unique<PreparedMap>(map, options)) {}

Synthesizer::~Synthesizer() = default;

CandidateResult Synthesizer::make(const Candidate& c) const {
  const Map& map = map_;
  const SynthesisOptions& o = opt_;
  const PreparedMap& p = *prepared_;
  CandidateResult m;
  const View& source = map.views[c.source];
  const Intrinsics& K = source.intrinsics;
  const double unit = 1.0 / o.metres_per_unit;
  if (near_cloud(p, map, K, c.pose, o.pruning.near_radius_m * unit, o.pruning.near_points)) {
    m.outcome = CandidateOutcome::near_cloud;
    return m;
  }
  const Eigen::Vector3f centre = c.pose.c.cast<float>();
  if (p.proxy && p.proxy->inside(centre, o.occlusion.inside_rays, o.occlusion.inside_back_fraction)) {
    m.outcome = CandidateOutcome::inside;
    return m;
  }
  std::function<bool(uint32_t)> occluded;
  if (p.proxy) {
    occluded = [&](uint32_t point) {
      const bool hidden = p.proxy->blocked(centre, point);
      m.occluded += hidden;
      return hidden;
    };
  }
  const std::vector<VisiblePoint> visible = p.visibility.visible(K, c.pose, occluded, mix_seed(c.seed, 0x0B5E7A7105ull));
  if (filled_bins(visible, K, o.selection.spread_bins) < o.selection.min_filled_bins) {
    m.outcome = CandidateOutcome::spread;
    return m;
  }
  SynthRandom rng(c.seed ^ 0xA0761D6478BD642Full);  // not the augmentation's stream
  SyntheticView& v = m.view;
  v.source = c.source;
  v.candidate = c.index;
  v.pose = c.pose;
  v.seed = c.seed;
  v.descriptor_noise = o.realism.descriptor_noise;
  v.keypoints.reserve(visible.size() * 3 / 2 + 8);
  for (const VisiblePoint& vp : visible) {
    SynthKeypoint k;
    k.set_observation({vp.point, vp.track_index});
    k.x = vp.x;
    k.y = vp.y;
    k.scale = vp.scale;
    k.orientation = vp.orientation;
    v.keypoints.push_back(k);
  }
  if (o.realism.pixel_noise) add_pixel_noise(v.keypoints, K, o.realism.pixel_sigma, rng);
  m.projected = uint32_t(v.keypoints.size());
  if (o.realism.outliers) {
    const uint32_t count = uint32_t(std::lround(p.outlier_fraction * double(visible.size())));
    add_random_outliers(v.keypoints, count, K, map, rng, p.outlier_pool);
    m.outliers = count;
    if (o.realism.unmatched_through_surfaces) {
      SegmentBlocked blocked;
      if (p.proxy) blocked = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return p.proxy->blocked_segment(a, b); };
      m.homography = add_surface_keypoints(v.keypoints, p.surface[c.source], c.source, map, K, c.pose, o.selection,
                                           o.realism.unmatched_all ? 0 : count, rng, blocked);
    } else {
      m.homography = add_homography_keypoints(v.keypoints, visible, c.source, p.unmatched[c.source], count, K, map,
                                              o.realism.homography_min_inliers, rng, o.selection.transfer_orientation);
    }
  }
  if (o.realism.uncovered_grid)
    m.uncovered = add_uncovered_keypoints(v.keypoints, visible, o.realism.uncovered_grid, K, map, rng,
                                          p.fill_pool(c.source, o.realism), o.realism.uncovered_at_source_keypoints);
  return m;
}

std::vector<SyntheticView> synthesize_views(const Map& map, const SynthesisOptions& o, SynthesisSummary* summary,
                                            const SynthesisProgress& progress) {
  const Clock::time_point t0 = Clock::now();
  check_synthesis_input(map);
  if (!(o.metres_per_unit > 0)) throw std::invalid_argument("synth: metres_per_unit must be positive");
  if (o.shards < 1 || o.shard >= o.shards)
    throw std::invalid_argument("synth: expected a shard i/n with 0 <= i < n, found " + std::to_string(o.shard) + "/" +
                                std::to_string(o.shards));
  SynthesisSummary s;
  const std::vector<Candidate> all = augment_poses(map.views, o.augmentation, o.metres_per_unit, o.seed);
  s.candidates = all.size();
  s.outlier_fraction = o.realism.outliers ? outlier_fraction_for(o.realism, map) : 0.0;

  DuplicateFilter repeats(o.pruning.duplicate_m / o.metres_per_unit, o.pruning.duplicate_deg);
  for (const View& v : map.views) repeats.add(v.pose);
  std::vector<const Candidate*> fresh;
  uint64_t survivors = 0;
  for (const Candidate& c : all) {
    if (repeats.add_unless_repeat(c.pose) && survivors++ % o.shards == o.shard) fresh.push_back(&c);
  }
  s.removed_duplicate = all.size() - survivors;

  const Synthesizer synthesizer(map, o);
  std::vector<CandidateResult> made(fresh.size());
  std::atomic<uint64_t> done{0};
  parallel_for(fresh.size(), o.threads, [&](std::size_t i) {
    made[i] = synthesizer.make(*fresh[i]);
    const uint64_t n = ++done;
    if (progress && (n % 256 == 0 || n == fresh.size())) progress(n, fresh.size());
  });

  std::vector<SyntheticView> views;
  s.min_keypoints = UINT64_MAX;
  for (CandidateResult& m : made) {
    s.occluded += m.occluded;
    switch (m.outcome) {
      case CandidateOutcome::near_cloud: ++s.removed_near_cloud; continue;
      case CandidateOutcome::inside: ++s.removed_inside; continue;
      case CandidateOutcome::spread: ++s.removed_spread; continue;
      case CandidateOutcome::kept: break;
    }
    s.projected += m.projected;
    s.outliers += m.outliers;
    s.homography += m.homography;
    s.homography_views += m.homography > 0;
    s.uncovered += m.uncovered;
    s.min_keypoints = std::min<uint64_t>(s.min_keypoints, m.view.keypoints.size());
    s.max_keypoints = std::max<uint64_t>(s.max_keypoints, m.view.keypoints.size());
    views.push_back(std::move(m.view));
  }
  if (views.empty()) s.min_keypoints = 0;
  s.kept = views.size();
  s.seconds = seconds_since(t0);
  if (summary) *summary = s;
  return views;
}

}  // namespace sppnet::synth
