#include "apps/import.h"

#include <cstdio>
#include <functional>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "apps/bad_input.h"
#include "apps/evaluation/held_out_views.h"
#include "apps/workspace/import_pipeline.h"
#include "apps/workspace/import_target.h"
#include "apps/sift_options.h"
#include "synth/sfm/image_size.h"
#include "synth/core/format_error.h"
#include "synth/io/cambridge.h"
#include "synth/io/colmap_database.h"
#include "synth/io/colmap_model.h"
#include "synth/io/dataset_names.h"
#include "synth/io/image_list.h"
#include "synth/io/nvm.h"
#include "synth/io/seven_scenes.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

struct SourceArgs {
  std::string source, images, test_list, test_poses, database, model;
  ImportOptions options;
  bool force = false;  // replace a workspace even if it holds models, reports or synthetic views
  bool allow_outside_names = false;  // image names may leave the dataset's folder (synth/io/dataset_names.h)
  std::string nvm_origin = "detect";  // NVM measurements: detect, centre or corner (synth/io/nvm.h)
};

// --nvm-origin for the verbs that read an NVM file.
void add_nvm_origin_option(CLI::App* cmd, SourceArgs& a) {
  cmd->add_option("--nvm-origin", a.nvm_origin,
                  "origin of the NVM measurements: centre (VisualSFM), corner (COLMAP's export) or detect "
                  "(default: negative measurements, else the better reprojection)")
      ->check(CLI::IsMember({"detect", "centre", "center", "corner"}));
}

// The NVM file read with the chosen origin; the summary says which origin and how well it reprojects.
synth::Map read_nvm_reporting(const std::string& path, const synth::io::ImageSizeFn& sizes, const SourceArgs& a) {
  synth::io::NvmReading reading;
  synth::Map map = synth::io::read_nvm(path, sizes, synth::io::parse_nvm_origin(a.nvm_origin), &reading);
  std::printf("NVM measurements: from the image %s (%s); median reprojection error %.3g px over %zu measurements\n",
              reading.origin == synth::io::NvmOrigin::corner ? "corner" : "centre", reading.reason.c_str(),
              reading.median_reprojection_px, reading.measurements);
  return map;
}

CLI::App* add_import_verb(CLI::App* import, const char* name, const char* help, SourceArgs& a,
                          const char* source_help) {
  CLI::App* cmd = import->add_subcommand(name, help);
  cmd->add_option("source", a.source, source_help)->required();
  cmd->add_option("-o,--output", a.options.output, "workspace folder to create (replaced if it is a workspace)")
      ->required();
  cmd->add_flag("--force", a.force, "replace the workspace even if it holds models/, reports/ or synth.views");
  cmd->add_flag("--allow-outside-names", a.allow_outside_names,
                "read image names that leave the dataset's folder (absolute, or with a '..' component); refused "
                "by default, so that a dataset's files cannot make an import open files elsewhere");
  cmd->add_option("--kind", a.options.kind, "indoor or outdoor: sets the encoder's grid (16 or 32 cells a side) and the synthesis ranges (±0.25 m about any "
                   "axis, or ±2.5 m along the ground plane and ±30° about its normal)")
      ->check(CLI::IsMember({"indoor", "outdoor"}));
  add_sift_options(cmd, a.options.sift, "SIFT features kept per image (0: all)");
  cmd->add_option("--metres-per-unit", a.options.metres_per_unit,
                  "length of one model unit in metres (SfM models are up to scale; default 1)")
      ->check(CLI::PositiveNumber & CLI::Range(1e-9, 1e9));
  return cmd;
}

// The verb's callback: the target checked (and leftovers of killed imports cleaned) before any source is read.
template <typename Import>
std::function<void()> checked_import(const SourceArgs* a, Import import) {
  return as_bad_input<synth::FormatError>([a, import] {
    prepare_import_target(a->options.output, a->force);
    synth::io::allow_names_outside_dataset(a->allow_outside_names);
    import(*a);
  });
}

std::string scene_name(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();
  return fs::is_directory(p) ? p.filename().string() : p.stem().string();
}

synth::io::ImageSizeFn sizes_from_images(const std::string& images_dir) {
  return [images_dir](const std::string& name) -> std::optional<std::pair<int, int>> {
    const std::string path = find_image(images_dir, name);
    const auto size = synth::read_image_size(path);
    if (!size) throw synth::FormatError::whole_file(path, "a readable image", "a missing or undecodable file");
    return size;
  };
}

synth::ImagePathFn images_in(const std::string& dir) {
  return [dir](const synth::View& v) { return find_image(dir, v.name); };
}

void mark_split(synth::Map& map, const std::string& test_list) {
  if (test_list.empty()) {
    for (synth::View& v : map.views) v.train = true;  // no list: every registered image trains
    return;
  }
  synth::io::apply_test_list(map, synth::io::read_image_list(test_list), test_list);
}

// Why a split by --test-list leaves no test view (a name the model lacks is an error, so only an empty list does).
std::string why_no_test_views(const std::string& test_list) {
  return test_list.empty() ? "no --test-list given, so every image trains" : test_list + " names no image";
}

void import_nvm(const SourceArgs& a) {
  if (a.images.empty()) throw std::invalid_argument("import nvm: --images DIR is required");
  synth::Map map = read_nvm_reporting(a.source, sizes_from_images(a.images), a);
  mark_split(map, a.test_list);
  ImportSource source{scene_name(a.source), "nvm " + a.source, synth::SceneKind::outdoor, images_in(a.images)};
  source.no_test_views_why = why_no_test_views(a.test_list);
  import_map(std::move(map), source, a.options);
}

// A list names images relative to --images, or (Cambridge-style, e.g. `images/test/frame-00000.png`) relative to
// the folder the list lies in: such a name becomes the image's name relative to --images.
std::vector<TestPose> names_relative_to_images(std::vector<TestPose> poses, const std::string& list,
                                               const std::string& images) {
  const fs::path images_dir = fs::absolute(images).lexically_normal();
  const fs::path list_dir = fs::absolute(list).parent_path();
  std::error_code ec;
  for (TestPose& p : poses) {
    if (fs::exists(images_dir / p.name, ec)) continue;
    const fs::path beside = (list_dir / p.name).lexically_normal();
    const fs::path inside = beside.lexically_relative(images_dir);
    if (fs::exists(beside, ec) && !inside.empty() && *inside.begin() != "..") p.name = inside.generic_string();
  }
  return poses;
}

// With a database, held-out test images take COLMAP's keypoints from it too (the workspace's features are COLMAP's).
void keypoints_from_database(std::vector<synth::View>& views,
                             const std::unordered_map<std::string, std::vector<synth::Keypoint>>& features,
                             const std::string& database) {
  for (synth::View& v : views) {
    const auto it = features.find(v.name);
    if (it == features.end()) {
      throw synth::FormatError::whole_file(database, "keypoints of every test image",
                                           "none of " + synth::quote_found(v.name) +
                                               " (extract the test images' features into it too, or import "
                                               "without --database)");
    }
    v.keypoints = it->second;
  }
}

using DatabaseFeatures = std::unordered_map<std::string, std::vector<synth::Keypoint>>;

// --database: the model's views take its keypoints and descriptors (no SIFT runs, every observation stays); the
// features are kept for the test images the model lacks. Nothing without a database.
DatabaseFeatures features_from_database(synth::Map& map, const std::string& database) {
  if (database.empty()) return {};
  DatabaseFeatures features = synth::io::read_colmap_database(database);
  synth::io::apply_colmap_database(map, features, database);
  return features;
}

void add_database_option(CLI::App* cmd, SourceArgs& a) {
  cmd->add_option("--database", a.database,
                  "COLMAP database.db: the model's own SIFT keypoints and descriptors (no extraction; test images "
                  "the model lacks must be in it too)");
}

void import_colmap(const SourceArgs& a) {
  if (a.images.empty()) throw std::invalid_argument("import colmap: --images DIR is required");
  if (!a.test_list.empty() && !a.test_poses.empty()) {
    throw std::invalid_argument("import colmap: give --test-list or --test-poses, not both");
  }
  synth::Map map = synth::io::read_colmap(a.source);
  // With the database the model's own keypoints gain descriptors; without it SIFT runs and is associated.
  const DatabaseFeatures features = features_from_database(map, a.database);
  ImportSource source{scene_name(a.source), "colmap " + a.source, synth::SceneKind::outdoor, images_in(a.images),
                      !a.database.empty()};
  if (a.test_poses.empty()) {
    mark_split(map, a.test_list);
    source.no_test_views_why = a.test_list.empty() ? "neither --test-list nor --test-poses given, so every image trains"
                                                   : why_no_test_views(a.test_list);
  } else {
    // Test images with poses of their own: those the model holds become its test views, the others join them.
    std::vector<TestPose> poses = read_test_poses(a.test_poses);
    if (!fs::is_directory(a.test_poses)) poses = names_relative_to_images(std::move(poses), a.test_poses, a.images);
    const std::vector<TestPose> outside = split_by_test_poses(map, poses, a.test_poses);
    source.held_out_test = held_out_views(outside, scene_camera(map, source.description));
    source.held_out_from = a.test_poses;
    source.no_test_views_why = a.test_poses + " holds no test pose";
    if (!a.database.empty()) keypoints_from_database(source.held_out_test, features, a.database);
  }
  import_map(std::move(map), source, a.options);
}

// Cambridge Landmarks: SCENE/reconstruction.nvm, dataset_train.txt, dataset_test.txt, images under SCENE.
void import_cambridge(const SourceArgs& a) {
  const fs::path dir(a.source);
  const std::string nvm = (dir / "reconstruction.nvm").string();
  const std::string train_list = (dir / "dataset_train.txt").string(), test_list = (dir / "dataset_test.txt").string();
  synth::Map map = read_nvm_reporting(nvm, sizes_from_images(a.source), a);
  const auto train = synth::io::read_cambridge_list(train_list);
  const auto test = synth::io::read_cambridge_list(test_list);
  const synth::io::SplitReport report = synth::io::apply_cambridge_split(map, train, test, test_list);
  if (!report.missing_train.empty()) {
    // Training frames the reconstruction did not register constrain no point: they cannot be used, say how many.
    std::fprintf(stderr, "note: %zu training images of the list are not in the reconstruction\n",
                 report.missing_train.size());
  }
  ImportSource source{scene_name(a.source), "cambridge " + a.source, synth::SceneKind::outdoor, images_in(a.source)};
  source.no_test_views_why = test_list + " lists no image";
  if (!report.missing_test.empty()) {
    // Test frames outside the reconstruction (a map built from the training images only) are tested all the
    // same: with the list's pose and the scene camera.
    const std::unordered_set<std::string> missing(report.missing_test.begin(), report.missing_test.end());
    std::vector<TestPose> outside;
    for (const synth::io::PoseEntry& e : test) {
      if (missing.count(e.name)) outside.push_back({e.name, e.pose, std::nullopt, test_list + ":" + std::to_string(e.line)});
    }
    source.held_out_test = held_out_views(outside, scene_camera(map, source.description));
    source.held_out_from = test_list;
  }
  import_map(std::move(map), source, a.options);
}

// Why a 7-Scenes import has no test views.
std::string why_no_test_views(const synth::io::SevenScenesReport& report, const std::string& scene_dir) {
  const std::string test_split = (fs::path(scene_dir) / "TestSplit.txt").string();
  if (report.test_sequences == 0) return test_split + " lists no sequence";
  if (report.test_folders_missing.empty()) {
    return "the model holds none of " + test_split + "'s frames and their folders hold no pose files";
  }
  std::string folders;
  for (const std::string& f : report.test_folders_missing) folders += (folders.empty() ? "" : ", ") + f;
  return "the model holds none of " + test_split + "'s frames and no pose files were found (no folder " + folders +
         " under " + scene_dir + ")";
}

// 7-Scenes: SCENE/TrainSplit.txt, TestSplit.txt, seq-XX/frame-XXXXXX.{color.png,pose.txt}; the map and the
// intrinsics from a COLMAP model (--model) whose image names are seq-XX/frame-XXXXXX.color.png. Test frames the
// model lacks (a map of the training frames only) are tested with their pose files' poses and the scene camera.
void import_seven_scenes(const SourceArgs& a) {
  if (a.model.empty()) throw std::invalid_argument("import 7scenes: --model DIR is required");
  synth::Map map = synth::io::read_colmap(a.model);
  const DatabaseFeatures features = features_from_database(map, a.database);
  const synth::io::SevenScenesReport report = synth::io::apply_seven_scenes(map, a.source, a.model);
  if (report.train + report.test > 0) {
    std::printf("model against the pose files: median gaps %.3f m and %.2f° over %zu frames\n",
                report.median_position_gap, report.median_rotation_gap_deg, report.train + report.test);
  }
  if (report.unused > 0) {
    std::fprintf(stderr, "note: %zu images of the model are in sequences of neither split\n", report.unused);
  }
  if (report.training_frames_outside > 0) {
    // Training frames the model did not register constrain no point: they cannot be used, say how many.
    std::fprintf(stderr, "note: %zu training frames with pose files are not in the model\n",
                 report.training_frames_outside);
  }
  ImportSource source{scene_name(a.source), "7scenes " + a.source, synth::SceneKind::indoor, images_in(a.source),
                      !a.database.empty()};
  if (!report.held_out_test.empty()) {
    std::vector<TestPose> outside;
    for (const synth::io::SevenScenesFrame& f : report.held_out_test) {
      outside.push_back({f.name, f.pose, std::nullopt, f.pose_file});
    }
    source.held_out_test = held_out_views(outside, scene_camera(map, source.description));
    source.held_out_from = "the pose files of " + (fs::path(a.source) / "TestSplit.txt").string() + "'s sequences";
    if (!a.database.empty()) keypoints_from_database(source.held_out_test, features, a.database);
  }
  source.no_test_views_why = why_no_test_views(report, a.source);
  import_map(std::move(map), source, a.options);
}

}  // namespace

void add_import_commands(CLI::App& app) {
  CLI::App* import = app.add_subcommand("import", "build a workspace (map, train and test views with SIFT) from a dataset");
  import->require_subcommand(1);

  auto* nvm = new SourceArgs;  // live as long as the App (the process)
  CLI::App* n = add_import_verb(import, "nvm", "a VisualSFM NVM_V3 reconstruction and its images", *nvm,
                                "the .nvm file");
  n->add_option("--images", nvm->images, "folder the NVM image names are relative to")->required();
  n->add_option("--test-list", nvm->test_list, "file naming the test images, one per line (default: none)");
  add_nvm_origin_option(n, *nvm);
  n->callback(checked_import(nvm, import_nvm));

  auto* colmap = new SourceArgs;
  CLI::App* c = add_import_verb(import, "colmap", "a COLMAP sparse model (text or binary) and its images", *colmap,
                                "the model folder (cameras, images, points3D)");
  c->add_option("--images", colmap->images, "folder the COLMAP image names are relative to")->required();
  c->add_option("--test-list", colmap->test_list, "file naming the test images, one per line (default: none)");
  c->add_option("--test-poses", colmap->test_poses,
                "test images with their poses: a Cambridge-style list or a COLMAP model folder; those the model "
                "lacks are tested with these poses (default: none)");
  add_database_option(c, *colmap);
  c->callback(checked_import(colmap, import_colmap));

  auto* cambridge = new SourceArgs;
  CLI::App* k = add_import_verb(import, "cambridge",
                                "a Cambridge Landmarks scene: reconstruction.nvm, dataset_train/test.txt, seq*/ frames",
                                *cambridge, "the scene folder");
  add_nvm_origin_option(k, *cambridge);
  k->callback(checked_import(cambridge, import_cambridge));

  auto* seven = new SourceArgs;
  CLI::App* s = add_import_verb(import, "7scenes",
                                "a 7-Scenes scene: TrainSplit/TestSplit.txt, seq-XX/ frames and pose files, a COLMAP model",
                                *seven, "the scene folder");
  s->add_option("--model", seven->model,
                "COLMAP model folder (text or binary) in the pose files' frame: the map and the intrinsics")
      ->required();
  add_database_option(s, *seven);
  s->callback(checked_import(seven, import_seven_scenes));
}

}  // namespace sppnet::apps
