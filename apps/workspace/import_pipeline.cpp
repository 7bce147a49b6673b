#include "apps/workspace/import_pipeline.h"

#include <cstdio>
#include <filesystem>
#include <iterator>
#include <stdexcept>

#include <unistd.h>

#include "synth/io/cambridge.h"
#include "synth/io/keypoint_association.h"
#include "synth/io/map_split.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

std::string find_image(const std::string& images_dir, const std::string& name) {
  const fs::path exact = fs::path(images_dir) / name;
  std::error_code ec;
  if (fs::exists(exact, ec)) return exact.string();
  const std::string stem = synth::io::name_without_extension(name);
  for (const char* ext : {".png", ".jpg", ".jpeg", ".PNG", ".JPG", ".JPEG"}) {
    const fs::path other = fs::path(images_dir) / (stem + ext);
    if (fs::exists(other, ec)) return other.string();
  }
  return exact.string();
}

namespace {

// SIFT for the train and test views only (the others leave the workspace anyway) and for the held-out test
// views, in one run.
synth::AssociationCounts extract_and_associate(synth::Map& map, std::vector<synth::View>& held_out,
                                               const ImportSource& source, const synth::SiftOptions& sift) {
  std::vector<std::size_t> used;
  std::vector<synth::View> used_views;
  for (std::size_t i = 0; i < map.views.size(); ++i) {
    if (map.views[i].train || map.views[i].test) {
      used.push_back(i);
      used_views.push_back(map.views[i]);
      used_views.back().keypoints.clear();
    }
  }
  used_views.insert(used_views.end(), held_out.begin(), held_out.end());
  auto found = synth::extract_sift_for_views(used_views, source.image_path, sift, progress_bar("SIFT"));
  std::vector<std::vector<synth::Keypoint>> per_view(map.views.size());
  for (std::size_t j = 0; j < used.size(); ++j) per_view[used[j]] = std::move(found[j]);
  for (std::size_t j = 0; j < held_out.size(); ++j) held_out[j].keypoints = std::move(found[used.size() + j]);
  return synth::associate_observations(map, std::move(per_view));
}

}  // namespace

void import_map(synth::Map map, const ImportSource& source, const ImportOptions& options) {
  if (options.output.empty()) throw std::invalid_argument("no workspace given: -o WS");
  // A map without points trains nothing and synthesises nothing: refused before SIFT runs, not after.
  if (map.points.empty()) {
    throw std::invalid_argument(source.description + ": expected a reconstruction with 3D points, found none");
  }
  synth::AssociationCounts matched;
  std::vector<synth::View> held_out = source.held_out_test;
  if (!source.has_descriptors) matched = extract_and_associate(map, held_out, source, options.sift);

  synth::SplitCounts removed;
  synth::TrainTestSplit split = synth::split_train_test(map, &removed);
  if (split.train.views.empty()) {
    throw std::invalid_argument(source.description + ": no training views (every view is a test view or unused)");
  }
  if (split.train.points.empty()) {
    throw std::invalid_argument(source.description + ": expected 3D points seen by the training views, found none "
                                "(every point is seen by test views only)");
  }
  synth::Workspace ws;
  ws.scene.name = source.name;
  ws.scene.kind = options.kind.empty() ? source.default_kind : synth::parse_scene_kind(options.kind);
  ws.scene.grid = synth::default_grid(ws.scene.kind);
  ws.scene.intrinsics = split.train.views.front().intrinsics;
  ws.scene.source = source.description;
  ws.scene.metres_per_unit = options.metres_per_unit;
  ws.scene.features = source.has_descriptors ? synth::kFeaturesColmapDatabase : synth::kFeaturesSift;
  ws.scene.max_features = source.has_descriptors ? 0 : options.sift.max_features;
  ws.map = std::move(split.train);
  ws.test = std::move(split.test);
  ws.test.insert(ws.test.end(), std::make_move_iterator(held_out.begin()), std::make_move_iterator(held_out.end()));
  synth::write_workspace(options.output, ws);

  std::printf("imported %s into %s\n", source.description.c_str(), options.output.c_str());
  for (const std::string& line : synth::describe_workspace(ws)) std::printf("%s\n", line.c_str());
  if (source.has_descriptors) {
    std::printf("observations matched to a keypoint: all (keypoints from the model's database)\n");
  } else {
    std::printf("observations matched to a keypoint: %zu of %zu (within %.0f px)\n", matched.matched,
                matched.observations, synth::kAssociationRadiusPx);
  }
  std::printf("test observations removed: %zu\n", removed.test_observations_dropped);
  std::printf("points removed (seen in fewer than 2 training views): %zu\n", removed.points_dropped);
  if (removed.unused_views) std::printf("views in neither list (left out): %zu\n", removed.unused_views);
  if (!held_out.empty()) {
    std::printf("test views not in the map (poses from %s): %zu\n", source.held_out_from.c_str(), held_out.size());
  }
  if (ws.test.empty()) {
    const std::string why =
        source.no_test_views_why.empty() ? "the source marks no image as a test image" : source.no_test_views_why;
    std::fprintf(stderr, "note: no test views: %s\n", why.c_str());
  }
}

}  // namespace sppnet::apps
