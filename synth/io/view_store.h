#pragma once
// View stores (train.views, test.views, later synth.views): the views of a workspace with their keypoints and
// descriptors, in the checked framing of io/checked_file.h with magic "SPPV", version 1. Payload:
//
//   uint64 view count, then per view:
//     name            bytes up to a NUL
//     intrinsics      int32 width, int32 height, float64 fx fy cx cy k1 k2
//     pose            float64 qw qx qy qz, float64 cx cy cz (world→camera q, camera centre c)
//     flags           uint8: bit 0 train, bit 1 test, bit 2 synthetic
//     keypoints       uint64 count, then per keypoint float64 x y scale orientation, 128 × uint8 descriptor
//
// Reading what was written gives back identical views (every double bit for bit).
#include <string>
#include <vector>

#include "synth/core/checked_file.h"
#include "synth/core/scene.h"

namespace sppnet::synth {

inline constexpr FileKind kViewStoreKind{"SPPV", 1, "a view store"};

void write_view_store(const std::string& path, const std::vector<View>& views);  // atomic
std::vector<View> read_view_store(const std::string& path);  // FormatError naming the file and view

}  // namespace sppnet::synth
