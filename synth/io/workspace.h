#pragma once
// A workspace folder, what `sppnet import` builds and every later verb reads:
//
//   WS/scene.json    name, kind (indoor|outdoor), grid, the scene's intrinsics, source, counts (JSON)
//   WS/map.bin       3D points and training observations (map_store.h, magic SPPM)
//   WS/train.views   training views with keypoints and descriptors (view_store.h, magic SPPV)
//   WS/test.views    test views, likewise; the map holds nothing of them
//
// A workspace is written whole or not at all: into a temporary sibling folder that is renamed at the end.
#include <cstddef>
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth {

enum class SceneKind { indoor, outdoor };

// The paper's grids: 16×16 cells indoors (7-Scenes), 32×32 outdoors (Cambridge).
int default_grid(SceneKind kind);
const char* scene_kind_name(SceneKind kind);
SceneKind parse_scene_kind(const std::string& name);  // std::invalid_argument unless indoor|outdoor

inline constexpr const char* kFeaturesSift = "sift";
inline constexpr const char* kFeaturesColmapDatabase = "colmap-database";

struct SceneInfo {
  std::string name;
  SceneKind kind = SceneKind::outdoor;
  int grid = 32;
  // The camera the network's input is normalised by: the first training view's (datasets use one camera).
  Intrinsics intrinsics;
  std::string source;  // what it was imported from, e.g. "nvm reconstruction.nvm"
  // Where the views' keypoints came from, so that query images (`localize`) are extracted the same way:
  // kFeaturesSift (sppnet's OpenCV SIFT, keeping the max_features strongest; 0: all) or kFeaturesColmapDatabase
  // (COLMAP's own SIFT, read from its database.db). Workspaces written before this was recorded read as SIFT with
  // the default 8192.
  std::string features = kFeaturesSift;
  int max_features = 8192;
  // Length of one model unit in metres (SfM models are up to scale): the synthetic views' perturbation ranges and
  // pruning distances are given in metres and converted with it. `import --metres-per-unit X` sets it; default 1.
  double metres_per_unit = 1.0;
  // The last `sppnet synth` run's summary (a JSON object as text: counts removed by each criterion, views kept,
  // keypoints per view); empty when no synthetic views were made. Informative only: synth.views is the truth.
  std::string synthesis;
};

struct Workspace {
  SceneInfo scene;
  Map map;                 // points + training views (map.views are train.views)
  std::vector<View> test;  // test views
};

inline constexpr const char* kSceneFile = "scene.json";
inline constexpr const char* kMapFile = "map.bin";
inline constexpr const char* kTrainViewsFile = "train.views";
inline constexpr const char* kTestViewsFile = "test.views";
inline constexpr const char* kSynthViewsFile = "synth.views";  // synth/synthesis/synthetic_store.h
inline constexpr int kSceneFormatVersion = 1;

// Writes every file into `dir`.tmp-<pid>, then renames it to `dir`. An existing workspace at `dir` is replaced;
// any other existing non-empty folder is refused (FormatError naming it) rather than overwritten.
void write_workspace(const std::string& dir, const Workspace& ws);
// Rewrites only scene.json of the workspace at `dir` (atomically), keeping every other file: how `synth` records
// its summary.
void write_scene_info(const std::string& dir, const Workspace& ws);
// Reads and checks every file; FormatError naming the file that is wrong.
Workspace read_workspace(const std::string& dir);

// Only the workspace's scene.json (its kind, grid, camera, …), without the stores; FormatError as read_workspace.
SceneInfo read_scene_info(const std::string& dir);

struct WorkspaceCounts {
  std::size_t cameras = 0;  // distinct intrinsics among all views
  std::size_t points = 0, observations = 0;
  std::size_t train_views = 0, test_views = 0;
  std::size_t train_keypoints = 0, test_keypoints = 0;
  std::size_t views_with_descriptors = 0;  // views whose keypoints carry SIFT descriptors
};
WorkspaceCounts count_workspace(const Workspace& ws);

// "name: value" lines, the summary `import` ends with and `info` prints.
std::vector<std::string> describe_workspace(const Workspace& ws);

}  // namespace sppnet::synth
