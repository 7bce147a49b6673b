#pragma once
// One shard of a sharded synthesis (SynthesisOptions::shard/shards; `sppnet synth WS --shard I/N`, or one rank
// of `mpirun -np N sppnet synth WS`), and the merge of all shards into the one-process result.
//
// WS/synth-shard-I-of-N.views, in the checked framing of io/checked_file.h with magic "SPSH", version 3. Payload:
//
//   uint32 shard I, uint32 shard count N, uint64 seed
//   summary: uint64 candidates, removed duplicate, near cloud, inside, spread, kept, projected, outliers,
//            homography, occluded, homography views, min keypoints, max keypoints, uncovered; float64 outlier
//            fraction, seconds
//   then the payload of a synthetic view store (synthetic_store.h): map fingerprint, views in candidate order
//
// Each shard holds the views of its share of the candidates that passed the repeat test; every shard ran that
// test on all candidates, so the merge only puts the views back into candidate order.
#include <cstdint>
#include <string>
#include <vector>

#include "synth/core/checked_file.h"
#include "synth/core/scene.h"
#include "synth/synthesis/synthesis_options.h"
#include "synth/synthesis/synthesizer.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

// Version 4: the settings fingerprint and a fingerprint of the map's content (not only its counts) after the seed.
inline constexpr FileKind kSynthShardKind{"SPSH", 4, "a synthesis shard"};

// Every setting that shapes the views (not the threads, not the shard), as text: shards of one run, and the ranks of
// one mpirun, must agree on it.
std::string synthesis_settings_text(const SynthesisOptions& o);
uint64_t synthesis_settings_fingerprint(const SynthesisOptions& o);  // FNV-1a of the text

struct SynthesisShard {
  uint32_t shard = 0, shards = 1;
  uint64_t seed = 0;
  uint64_t settings = 0;  // FNV-1a of synthesis_settings_text: a merge refuses shards of other settings
  SynthesisSummary summary;
  std::vector<SyntheticView> views;
};

// "synth-shard-I-of-N.views"
std::string synthesis_shard_file(uint32_t shard, uint32_t shards);

void write_synthesis_shard(const std::string& path, const Map& map, const SynthesisShard& shard);
// FormatError naming the file when it is damaged, made from another map (its points or tracks, not only their
// counts), or its shard number is impossible.
SynthesisShard read_synthesis_shard(const std::string& path, const Map& map);

// The union of shards 0..N-1 of one run, in candidate order, with the summary of the whole. FormatError naming
// `where` (the folder or file the shards came from) when one is missing or repeated, or the shards disagree on
// N, the seed or the candidates (shards of different runs).
std::vector<SyntheticView> merge_synthesis_shards(std::vector<SynthesisShard> shards, const std::string& where,
                                                  SynthesisSummary* summary = nullptr);

}  // namespace sppnet::synth
