#pragma once
// `sppnet map --colmap`: the training images' map built by COLMAP itself (the Debian package, CPU only) with the
// known poses — its SIFT on every image, its matching of the pairs sppnet map would match, its geometric
// verification, and `point_triangulator` into a model whose poses are the given ones — read back with its
// database as `import colmap --database` reads it. A peer for `sppnet map`'s own pipeline.
#include <string>
#include <vector>

#include "synth/sfm/sift.h"
#include "synth/sfm/pair_selection.h"
#include "synth/core/scene.h"

namespace sppnet::apps {

struct ColmapMapInput {
  std::string images_dir;                 // DIR/images: every name below is relative to it
  std::vector<synth::View> train, test;   // poses and cameras known; names relative to images_dir
  std::vector<synth::mapping::ImagePair> pairs;  // training images to match
  synth::SiftOptions sift;
  std::string work_dir;                   // scratch folder (created, removed by the caller)
};

struct ColmapMapResult {
  synth::Map map;                         // views: `train` in order, with COLMAP's keypoints; points triangulated
  std::vector<std::vector<synth::Keypoint>> test_keypoints;  // COLMAP's keypoints of each test image
};

// Whether `colmap` is on PATH.
bool colmap_available();

// std::invalid_argument when colmap is not on PATH or the camera is not a pinhole; std::runtime_error with the
// tail of COLMAP's log when one of its commands fails.
ColmapMapResult build_map_with_colmap(const ColmapMapInput& input, bool print_progress);

}  // namespace sppnet::apps
