#pragma once
// WS/synth.views: the synthetic views of a workspace, compact (synthetic_view.h), in the checked framing of
// io/checked_file.h with magic "SPPS", version 1. Payload:
//
//   map fingerprint   uint64 points, uint64 observations, uint64 training views (the map the references index)
//   uint64 view count, then per view:
//     uint32 source, uint32 candidate, float64 qw qx qy qz cx cy cz, uint64 seed, uint8 descriptor noise (0|1),
//     uint32 keypoint count, then per keypoint: uint8 kind, uint32 a, uint32 b, float32 x y scale orientation
//
// 25 bytes a keypoint: 61 000 views of 1 000 keypoints take ~1.5 GB, against ~10 GB as Views.
#include <cstdint>
#include <string>
#include <vector>

#include "synth/core/checked_file.h"
#include "synth/core/scene.h"
#include "synth/synthesis/synthetic_view.h"

namespace sppnet::synth {

// Version 2: the fingerprint of the map's content before the payload (version 1, still read, had its counts only).
inline constexpr FileKind kSynthStoreKind{"SPPS", 2, "a synthetic view store", 1};

// The map's points, tracks and view names: views of another workspace whose counts happen to agree (the same model,
// its points moved) are told apart.
uint64_t map_content_fingerprint(const Map& map);

void write_synthetic_views(const std::string& path, const Map& map, const std::vector<SyntheticView>& views);
// FormatError naming the file (and view) when it is damaged, made from another map, or a reference points
// outside the map.
std::vector<SyntheticView> read_synthetic_views(const std::string& path, const Map& map);

// The payload alone (map fingerprint, views), for files that carry synthetic views among other things
// (synthesis_shard.h). The reader is left after the last view.
void write_synthetic_view_payload(ByteWriter& out, const Map& map, const std::vector<SyntheticView>& views);
std::vector<SyntheticView> read_synthetic_view_payload(ByteReader& in, const Map& map);

}  // namespace sppnet::synth
