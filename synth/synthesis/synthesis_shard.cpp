#include "synth/synthesis/synthesis_shard.h"

#include <algorithm>
#include <bit>
#include <tuple>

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

std::string synthesis_shard_file(uint32_t shard, uint32_t shards) {
  return "synth-shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".views";
}

void write_synthesis_shard(const std::string& path, const Map& map, const SynthesisShard& shard) {
  ByteWriter out = begin_checked_file(kSynthShardKind);
  out.u32(shard.shard);
  out.u32(shard.shards);
  out.u64(shard.seed);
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
    if (s.seed != first.seed || s.summary.candidates != first.summary.candidates ||
        s.summary.removed_duplicate != first.summary.removed_duplicate)
      throw FormatError::whole_file(where, "shards of one run (seed, candidates and repeats alike)",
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
