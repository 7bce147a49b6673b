#pragma once
// The map file of a workspace (map.bin): the 3D points and their tracks, in the checked framing of
// io/checked_file.h with magic "SPPM", version 1. Track view indices index the workspace's training views
// (train.views), whose keypoints the keypoint indices name. Payload:
//
//   uint64 point count, then per point:
//     float64 x y z, uint8 r g b, uint32 track length, then per observation uint32 view, uint32 keypoint
#include <string>
#include <vector>

#include "synth/core/checked_file.h"
#include "synth/core/scene.h"

namespace sppnet::synth {

inline constexpr FileKind kMapFileKind{"SPPM", 1, "a map file"};

void write_map_points(const std::string& path, const std::vector<MapPoint>& points);  // atomic
// FormatError naming the file and point. References are checked against views by check_map_references.
std::vector<MapPoint> read_map_points(const std::string& path);

// Every observation names an existing view and keypoint; FormatError naming `path` and the point otherwise.
void check_map_references(const std::vector<MapPoint>& points, const std::vector<View>& views,
                          const std::string& path);

}  // namespace sppnet::synth
