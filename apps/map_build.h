#pragma once
// `sppnet map DIR -o WS`: a workspace from a folder of images with KNOWN poses (what `sppnet scene render`
// writes), by matching SIFT between training images and triangulating with the known poses — the map an SfM
// import would give, without estimating any pose. Test images are extracted but never enter the map.
//
//   DIR/images/…            the images (names in the model are relative to DIR/images)
//   DIR/sparse/             a COLMAP model (text or binary) of every image: poses and the camera, no points needed
//   DIR/dataset_train.txt   Cambridge-style lists (names relative to DIR, camera centre, world→camera quaternion)
//   DIR/dataset_test.txt
//   DIR/render.json         optional: {"kind": "outdoor"|"indoor", "metres_per_unit": x}
//
// Training views take their poses and cameras from the model; test views take their poses from the test list
// and the scene camera (the first training view's). Views are named relative to DIR (images/train/…), the lists
// may name them so or as the model does.
#include <cstddef>
#include <string>

#include <CLI/CLI.hpp>

#include "synth/sfm/sift.h"

namespace sppnet::apps {

struct MapOptions {
  std::string input;      // DIR
  std::string output;     // -o WS
  std::string kind;       // --kind; empty: render.json's, else outdoor
  synth::SiftOptions sift;  // --max-features, --threads (also the matching threads)
  int neighbours = 8;     // pairs: each training image with its k nearest
  bool colmap = false;    // --colmap: COLMAP extracts, matches and triangulates instead
  bool force = false;     // --force: replace a workspace even if it holds models, reports or synthetic views
  bool print = true;      // progress on stderr and the summary on stdout
};

struct MapSummary {
  std::string output;
  std::size_t train_views = 0, test_views = 0;
  std::size_t pairs = 0, putative_matches = 0, verified_matches = 0;
  std::size_t tracks = 0, inconsistent_tracks = 0;
  std::size_t points = 0, observations = 0;
  double mean_track_length = 0;
  double median_reprojection_px = 0;
  double seconds = 0;  // wall time of the whole build
  double sift_seconds = 0, matching_seconds = 0, triangulation_seconds = 0;  // of its stages
};

// Builds and writes the workspace; FormatError / std::invalid_argument on bad input, with nothing written.
MapSummary build_map(const MapOptions& options);

void add_map_command(CLI::App& app);

}  // namespace sppnet::apps
