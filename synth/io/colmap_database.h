#pragma once
// COLMAP's database.db (SQLite): the SIFT keypoints and descriptors a COLMAP model was built from, so a model
// is usable without extracting features again. Tables read:
//
//   images(image_id, name, …)
//   keypoints(image_id, rows, cols, data)     data: rows × cols float32, cols 2 (x y), 4 (x y scale orientation)
//                                             or 6 (x y a11 a12 a21 a22, the affine shape)
//   descriptors(image_id, rows, cols, data)   data: rows × 128 uint8
//
// Positions are in COLMAP's pixel convention, which is ours. An affine shape becomes scale = √|det A| and
// orientation = atan2(a21, a11) (conventions.h).
#include <string>
#include <unordered_map>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

// Keypoints with descriptors per image name. FormatError naming the file and image for a missing table, a
// blob whose size disagrees with rows × cols, an unsupported column count, or descriptors whose count
// differs from the keypoints'.
std::unordered_map<std::string, std::vector<Keypoint>> read_colmap_database(const std::string& path);

// Gives each view of a COLMAP map the database's keypoints. A model's POINT2D_IDX is the database keypoint
// index, so tracks stay as they are; the database must hold as many keypoints as the view has points2D, at
// the same positions (within 0.01 px: text models round). FormatError naming the database otherwise.
void apply_colmap_database(Map& map, const std::unordered_map<std::string, std::vector<Keypoint>>& features,
                           const std::string& path);

}  // namespace sppnet::synth::io
