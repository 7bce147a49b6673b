#pragma once
// What every `sppnet import` source shares once its map is read and its views are marked train/test:
// SIFT for the views that are used, observations linked to keypoints, test information removed from the map,
// the workspace written whole, and the summary printed.
#include <functional>
#include <string>
#include <vector>

#include "apps/report/progress_bar.h"
#include "synth/sfm/sift.h"
#include "synth/core/scene.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

struct ImportOptions {
  std::string output;             // -o WS
  std::string kind;               // --kind; empty: the source's default
  synth::SiftOptions sift;        // --max-features, --threads
  double metres_per_unit = 1.0;   // --metres-per-unit: SfM models are up to scale (synth's ranges are in metres)
};

struct ImportSource {
  std::string name;           // scene name for scene.json
  std::string description;    // e.g. "nvm reconstruction.nvm"
  synth::SceneKind default_kind = synth::SceneKind::outdoor;
  synth::ImagePathFn image_path;  // the image file of a view
  bool has_descriptors = false;   // keypoints already carry descriptors (COLMAP database): no SIFT run
  // Test images the map does not hold (held_out_views.h), with their poses and cameras: SIFT runs for them with
  // the map's views (with has_descriptors they must carry their keypoints already) and they join the test views.
  std::vector<synth::View> held_out_test;
  std::string held_out_from;      // where their poses came from, for the summary
  // Why the import has no test views, should it end with none: the note says so rather than leave it silent.
  std::string no_test_views_why;
};

// Runs the shared steps on `map` and prints the summary to stdout; FormatError / std::invalid_argument on bad
// input, with nothing written.
void import_map(synth::Map map, const ImportSource& source, const ImportOptions& options);


// `images_dir`/name, or failing that the same name with another image extension (.png, .jpg, .jpeg in either
// case), or `images_dir`/name when none exists (reading it then names the missing file).
std::string find_image(const std::string& images_dir, const std::string& name);

}  // namespace sppnet::apps
