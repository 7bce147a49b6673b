#include "synth/synthesis/synthesis_shard.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <tuple>

#include "synth/core/fingerprint.h"
#include "synth/core/format_error.h"
#include "synth/synthesis/synthetic_store.h"

namespace sppnet::synth {
namespace {

// The summary's counts in file order.
std::vector<uint64_t*> counts(SynthesisSummary& s) {
  return {&s.candidates, &s.removed_duplicate, &s.removed_near_cloud, &s.removed_inside, &s.removed_spread,
          &s.kept,       &s.projected,         &s.outliers,           &s.homography,     &s.occluded,
          &s.homography_views, &s.min_keypoints, &s.max_keypoints, &s.uncovered};
}

std::string shard_name(uint32_t shard, uint32_t shards) { return std::to_string(shard) + "/" + std::to_string(shards); }

}  // namespace

std::string synthesis_settings_text(const SynthesisOptions& o) {
  const AugmentationOptions& a = o.augmentation;
  const PruningOptions& p = o.pruning;
  const SelectionOptions& s = o.selection;
  const RealismOptions& r = o.realism;
  const OcclusionOptions& c = o.occlusion;
  char b[768];
  std::snprintf(b, sizeof b,
                "outdoor %d, per pose %u, shift %.17g m, turn %.17g deg; duplicates %.17g m %.17g deg, near %.17g m "
                "%u points; scale %.17g to %.17g px, angle %.17g deg, bins %u of %u; descriptor noise %d, pixel noise "
                "%d (%.17g), outliers %d (%.17g, from training %d, unmatched %d), homography from %u inliers, "
                "uncovered grid %u (from source %d, at its keypoints %d); occlusion %d (%u neighbours, radius %.17g, %u rays, back %.17g); "
                "metres per unit %.17g, seed %llu%s",
                a.outdoor, a.per_pose, a.shift_m, a.turn_deg, p.duplicate_m, p.duplicate_deg, p.near_radius_m,
                p.near_points, s.min_scale_px, s.max_scale_px, s.max_angle_deg, s.min_filled_bins, s.spread_bins,
                r.descriptor_noise, r.pixel_noise, r.pixel_sigma, r.outliers, r.outlier_fraction,
                r.outlier_fraction_from_training, r.unmatched_outlier_descriptors, r.homography_min_inliers,
                r.uncovered_grid, r.uncovered_from_source, r.uncovered_at_source_keypoints, c.enabled, c.neighbours, c.radius_factor, c.inside_rays,
                c.inside_back_fraction, o.metres_per_unit, (unsigned long long)o.seed,
                // Appended only when on, so that the settings (and fingerprints) of stores made before it stay.
                !r.unmatched_through_surfaces ? ""
                : r.unmatched_all             ? "; unmatched through surfaces, all"
                                              : "; unmatched through surfaces");
  return std::string(b) + (s.transfer_orientation ? "; orientation transferred" : "") +
         (s.random_observation ? "; descriptors from a random observation" : "");
}

uint64_t synthesis_settings_fingerprint(const SynthesisOptions& o) { return fnv1a(synthesis_settings_text(o)); }

std::string synthesis_shard_file(uint32_t shard, uint32_t shards) {
  return "synth-shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".views";
}

void write_synthesis_shard(const std::string& path, const Map& map, const SynthesisShard& shard) {
  ByteWriter out = begin_checked_file(kSynthShardKind);
  out.u32(shard.shard);
  out.u32(shard.shards);
  out.u64(shard.seed);
  out.u64(shard.settings);
  out.u64(map_content_fingerprint(map));
  SynthesisSummary s = shard.summary;
  for (uint64_t* c : counts(s)) out.u64(*c);
  out.f64(s.outlier_fraction);
  out.f64(s.seconds);
  write_synthetic_view_payload(out, map, shard.views);
  finish_checked_file(out, path);
}

SynthesisShard read_synthesis_shard(const std::string& path, const Map& map) {
  ByteReader in = open_checked_file(path, kSynthShardKind);
  SynthesisShard shard;
  shard.shard = in.u32("the shard number");
  shard.shards = in.u32("the shard count");
  if (shard.shards == 0 || shard.shard >= shard.shards)
    in.fail("a shard I of N with I < N", shard_name(shard.shard, shard.shards));
  shard.seed = in.u64("the seed");
  shard.settings = in.u64("the settings fingerprint");
  if (in.u64("the map's fingerprint") != map_content_fingerprint(map))
    in.fail("a shard made from this workspace's map (run sppnet synth --shard again)", "a shard of another map");
  for (uint64_t* c : counts(shard.summary)) *c = in.u64("a summary count");
  shard.summary.outlier_fraction = in.finite_f64("the shard's outlier fraction");
  shard.summary.seconds = in.finite_f64("the shard's seconds");
  shard.views = read_synthetic_view_payload(in, map);
  in.expect_end(std::to_string(shard.views.size()) + " synthetic views");
  return shard;
}

std::vector<SyntheticView> merge_synthesis_shards(std::vector<SynthesisShard> shards, const std::string& where,
                                                  SynthesisSummary* summary) {
  if (shards.empty()) throw FormatError::whole_file(where, "synthesis shards", "none");
  const SynthesisShard& first = shards[0];
  std::vector<bool> seen(first.shards, false);
  for (const SynthesisShard& s : shards) {
    const std::string name = "shard " + shard_name(s.shard, s.shards);
    if (s.shards != first.shards || s.shard >= first.shards)
      throw FormatError::whole_file(where, "shards of one count " + std::to_string(first.shards), name);
    if (s.seed != first.seed || s.settings != first.settings || s.summary.candidates != first.summary.candidates ||
        s.summary.removed_duplicate != first.summary.removed_duplicate)
      throw FormatError::whole_file(where, "shards of one run (seed, settings, candidates and repeats alike)",
                                    name + " of another run");
    if (seen[s.shard]) throw FormatError::whole_file(where, "each shard once", name + " twice");
    seen[s.shard] = true;
  }
  if (const auto missing = std::find(seen.begin(), seen.end(), false); missing != seen.end())
    throw FormatError::whole_file(where, "all " + std::to_string(first.shards) + " shards",
                                  "no shard " + shard_name(uint32_t(missing - seen.begin()), first.shards));

  std::vector<SynthesisSummary> summaries;
  std::vector<SyntheticView> views;
  for (SynthesisShard& s : shards) {
    summaries.push_back(s.summary);
    std::move(s.views.begin(), s.views.end(), std::back_inserter(views));
  }
  // Candidate order, as one process makes them: view-major, then k.
  std::sort(views.begin(), views.end(), [](const SyntheticView& a, const SyntheticView& b) {
    return std::tie(a.source, a.candidate) < std::tie(b.source, b.candidate);
  });
  if (summary) *summary = SynthesisSummary::merged(summaries);
  return views;
}

}  // namespace sppnet::synth
