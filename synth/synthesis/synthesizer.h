#pragma once
// Algorithm 1 of the paper, plus visibility: training poses → candidate poses → pruned poses → synthetic views.
//
//   1. augment_poses: per_pose candidates around every training pose (pose_augmentation.h)
//   2. repeats: within 0.1 m and 1° of a training pose or of a candidate kept before it (duplicate_filter.h;
//      candidates are taken in order: view-major, then k)
//   3. near the cloud: more than 25 map points inside the frustum within 1 m of the centre (Embree point query)
//   4. inside a structure (occlusion on): a fan of rays from the centre meets mostly back faces (surface_proxy.h)
//   5. projection and selection (map_visibility.h), each point's segment to the camera tested for occlusion
//   6. spread: at least 4 of 4×4 image bins hold a projected point
//   7. realism (realism.h): pixel noise, random outliers, homography-moved unmatched source keypoints
// Steps 3–7 run in parallel over candidates; each candidate draws only from its own seed, so the views are the
// same whatever the thread count. Step 2 is cheap and depends on the order of candidates: every shard
// (SynthesisOptions::shard) runs it on all of them and then makes only its share of the survivors, so shards
// need no exchange until their views are merged.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "synth/core/scene.h"
#include "synth/synthesis/pose_augmentation.h"
#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

struct SynthesisSummary {
  uint64_t candidates = 0;
  uint64_t removed_duplicate = 0, removed_near_cloud = 0, removed_inside = 0, removed_spread = 0;
  uint64_t kept = 0;
  uint64_t projected = 0, outliers = 0, homography = 0;  // keypoints of the kept views, by kind
  uint64_t uncovered = 0;         // keypoints filled into cells where no map point projects (an option)
  uint64_t occluded = 0;          // points that passed the criteria but were hidden by the surface proxy
  uint64_t homography_views = 0;  // kept views with homography-moved keypoints (≥ 50 shared inliers)
  uint64_t min_keypoints = 0, max_keypoints = 0;
  double outlier_fraction = 0;    // random outliers per projected point (0 without outliers)
  double seconds = 0;

  std::string json() const;  // the object scene.json records as "synthesis"
  // The summary of the union of shards (each a summary of one shard of the same candidates): counts add up, the
  // candidates and repeats are every shard's own, seconds the slowest shard's.
  static SynthesisSummary merged(const std::vector<SynthesisSummary>& shards);
};

struct PreparedMap;  // the map's indexes: point BVH, visibility buckets, surface proxy, unmatched keypoints

enum class CandidateOutcome { kept, near_cloud, inside, spread };

struct CandidateResult {
  CandidateOutcome outcome = CandidateOutcome::kept;
  SyntheticView view;             // when kept
  uint64_t occluded = 0;          // points the surface proxy hid
  uint32_t projected = 0, outliers = 0, homography = 0, uncovered = 0;
};

// Steps 3–7 for one candidate at a time, on indexes built once. Thread-safe.
class Synthesizer {
 public:
  // `map` must outlive the synthesizer; check_synthesis_input(map) first.
  Synthesizer(const Map& map, const SynthesisOptions& options);
  ~Synthesizer();
  CandidateResult make(const Candidate& candidate) const;

 private:
  const Map& map_;
  SynthesisOptions opt_;
  std::unique_ptr<PreparedMap> prepared_;
};

using SynthesisProgress = std::function<void(uint64_t done, uint64_t total)>;

// Throws std::invalid_argument for a map with no training views, no points, or keypoints without descriptors or
// SIFT scales, or a shard outside 0..shards-1 (the message says which). The views come in candidate order
// (view-major, then k).
std::vector<SyntheticView> synthesize_views(const Map& map, const SynthesisOptions& options,
                                            SynthesisSummary* summary = nullptr,
                                            const SynthesisProgress& progress = {});

// The checks synthesize_views makes first, for callers that want to fail before any other work.
void check_synthesis_input(const Map& map);

}  // namespace sppnet::synth
