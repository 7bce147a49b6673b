#include "apps/map_build.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/bad_input.h"
#include "apps/workspace/import_pipeline.h"
#include "apps/workspace/import_target.h"
#include "apps/workspace/map_colmap.h"
#include "apps/sift_options.h"
#include "synth/core/clock.h"
#include "synth/sfm/image_size.h"
#include "synth/core/format_error.h"
#include "synth/io/cambridge.h"
#include "synth/io/colmap_model.h"
#include "synth/sfm/known_pose_mapper.h"
#include "synth/core/parallel_for.h"
#include "synth/sfm/image_file.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

// What render.json says about the scene; both optional there.
struct RenderInfo {
  std::optional<synth::SceneKind> kind;
  double metres_per_unit = 1.0;
};

RenderInfo read_render_info(const fs::path& dir) {
  const std::string path = (dir / "render.json").string();
  RenderInfo info;
  std::error_code ec;
  if (!fs::exists(path, ec)) return info;
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw synth::FormatError::whole_file(path, "a readable file", "a read error");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw synth::FormatError::whole_file(path, "JSON", e.what());
  }
  if (!j.is_object()) throw synth::FormatError::whole_file(path, "a JSON object", j.dump().substr(0, 60));
  if (j.contains("kind")) {
    const nlohmann::json& k = j["kind"];
    if (!k.is_string() || (k != "indoor" && k != "outdoor")) {
      throw synth::FormatError::whole_file(path, "\"kind\": \"indoor\" or \"outdoor\"", k.dump());
    }
    info.kind = synth::parse_scene_kind(k.get<std::string>());
  }
  if (j.contains("metres_per_unit")) {
    const nlohmann::json& m = j["metres_per_unit"];
    if (!m.is_number() || !(m.get<double>() > 0) || !std::isfinite(m.get<double>())) {
      throw synth::FormatError::whole_file(path, "\"metres_per_unit\": a number > 0", m.dump());
    }
    info.metres_per_unit = m.get<double>();
  }
  return info;
}

// The model names images relative to DIR/images, the lists relative to DIR ("images/train/frame-00000.png").
class ModelIndex {
 public:
  explicit ModelIndex(const synth::Map& model) {
    for (std::size_t i = 0; i < model.views.size(); ++i) by_name_.emplace(model.views[i].name, i);
  }

  std::optional<std::size_t> find(const std::string& list_name) const {
    const fs::path name = fs::path(list_name).lexically_normal();
    const fs::path under_images = name.lexically_relative("images");
    for (const fs::path& key : {under_images, name}) {
      if (key.empty() || *key.begin() == "..") continue;
      const auto it = by_name_.find(key.generic_string());
      if (it != by_name_.end()) return it->second;
    }
    return std::nullopt;
  }

 private:
  std::unordered_map<std::string, std::size_t> by_name_;
};

// Where list and model disagree most about one image's pose: a convention check.
struct PoseGap {
  double position = 0, rotation_deg = 0;
};

struct MapInput {
  std::vector<synth::View> train, test;
  std::vector<std::string> train_model_names, test_model_names;  // relative to DIR/images, as the model has them
  synth::Intrinsics camera;
  PoseGap gap;
};

MapInput read_input(const fs::path& dir) {
  const std::string sparse = (dir / "sparse").string();
  const std::string train_list = (dir / "dataset_train.txt").string(), test_list = (dir / "dataset_test.txt").string();
  const synth::Map model = synth::io::read_colmap(sparse);
  const auto train_entries = synth::io::read_cambridge_list(train_list);
  const auto test_entries = synth::io::read_cambridge_list(test_list);
  if (train_entries.empty()) {
    throw synth::FormatError::whole_file(train_list, "at least one training image", "an empty list");
  }
  const ModelIndex index(model);
  std::vector<int> listed(model.views.size(), 0);  // 1: train, 2: test
  MapInput in;
  auto resolve = [&](const synth::io::PoseEntry& e, const std::string& list, int which) {
    const std::optional<std::size_t> i = index.find(e.name);
    if (!i) throw synth::FormatError::at_line(list, e.line, "an image of the model in " + sparse, synth::quote_found(e.name));
    if (listed[*i]) {
      throw synth::FormatError::at_line(list, e.line, "each image in one list, once",
                                        synth::quote_found(e.name) + (listed[*i] == 1 ? ", a training image" : " again"));
    }
    listed[*i] = which;
    const synth::View& m = model.views[*i];
    in.gap.position = std::max(in.gap.position, synth::position_error(m.pose, e.pose));
    in.gap.rotation_deg = std::max(in.gap.rotation_deg, synth::rotation_error_deg(m.pose, e.pose));
    return *i;
  };
  // Views are named relative to DIR (images/…, as the lists spell them in the layout above), whichever way a
  // list spelt the name, so every image is found at DIR/name.
  const auto dataset_name = [](const std::string& model_name) { return (fs::path("images") / model_name).generic_string(); };
  for (const auto& e : train_entries) {
    const std::size_t i = resolve(e, train_list, 1);
    synth::View v = model.views[i];
    v.name = dataset_name(model.views[i].name);
    v.keypoints.clear();
    v.train = true;
    v.test = false;
    in.train_model_names.push_back(model.views[i].name);
    in.train.push_back(std::move(v));
  }
  in.camera = in.train.front().intrinsics;
  for (const auto& e : test_entries) {
    const std::size_t i = resolve(e, test_list, 2);
    synth::View v;
    v.name = dataset_name(model.views[i].name);
    v.intrinsics = in.camera;  // the scene camera, as a query image would be read
    v.pose = e.pose;           // the list's pose: honest protocols keep test poses out of the map's source
    v.test = true;
    in.test_model_names.push_back(model.views[i].name);
    in.test.push_back(std::move(v));
  }
  return in;
}

// Every image's size from its header before any extraction, so a missing or wrong image late in a list fails at
// once and names the file.
void check_images(const fs::path& dir, const std::vector<synth::View>& views) {
  for (const synth::View& v : views) {
    const std::string path = (dir / v.name).string();
    const auto size = synth::read_image_size(path);
    if (!size) throw synth::FormatError::whole_file(path, "a readable image", "a missing or undecodable file");
    if (*size != std::make_pair(v.intrinsics.width, v.intrinsics.height)) {
      throw synth::FormatError::whole_file(
          path, std::to_string(v.intrinsics.width) + "x" + std::to_string(v.intrinsics.height) + " pixels (the camera's size)",
          std::to_string(size->first) + "x" + std::to_string(size->second));
    }
  }
}

// Each point takes the colour of the pixel under its first observation; each image is read once.
void colour_points(const fs::path& dir, synth::Map& map, int threads) {
  std::vector<std::vector<std::size_t>> points_of_view(map.views.size());
  for (std::size_t p = 0; p < map.points.size(); ++p) points_of_view[map.points[p].track.front().view].push_back(p);
  synth::parallel_for(map.views.size(), threads, [&](std::size_t v) {
    if (points_of_view[v].empty()) return;
    const std::string path = (dir / map.views[v].name).string();
    const cv::Mat bgr = synth::read_image(path, cv::IMREAD_COLOR);
    for (std::size_t p : points_of_view[v]) {
      const synth::Keypoint& k = map.views[v].keypoints[map.points[p].track.front().keypoint];
      // Pixel i covers [i, i + 1) in our corner convention.
      const int x = std::clamp(static_cast<int>(std::floor(k.x)), 0, bgr.cols - 1);
      const int y = std::clamp(static_cast<int>(std::floor(k.y)), 0, bgr.rows - 1);
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      map.points[p].rgb = {c[2], c[1], c[0]};
    }
  });
}

std::string scene_name(const fs::path& dir) {
  fs::path p = dir.lexically_normal();
  if (!p.has_filename()) p = p.parent_path();
  const std::string name = fs::absolute(p).lexically_normal().filename().string();
  return name.empty() ? "scene" : name;
}

// Observations per point and the median reprojection error of a map built elsewhere (COLMAP).
void measure_map(const synth::Map& map, synth::mapping::MapperCounts& counts) {
  std::vector<double> errors;
  for (const synth::MapPoint& p : map.points) {
    for (const synth::Observation& o : p.track) {
      const synth::View& v = map.views[o.view];
      const auto px = synth::project(v.intrinsics, v.pose, p.xyz);
      const synth::Keypoint& k = v.keypoints[o.keypoint];
      errors.push_back(px ? std::hypot(px->x() - k.x, px->y() - k.y) : std::numeric_limits<double>::infinity());
    }
  }
  synth::mapping::summarise_points(map.points.size(), errors, counts);
}

// The scratch folder of a COLMAP run, removed however the run ends.
struct ScratchDir {
  fs::path path;
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// --colmap: COLMAP's keypoints, matches and points; the views keep the lists' names.
synth::Map map_with_colmap(const fs::path& dir, MapInput& in, const MapOptions& options,
                           synth::mapping::MapperCounts& counts) {
  ColmapMapInput c;
  c.images_dir = (dir / "images").string();
  c.train = in.train;
  c.test = in.test;
  for (std::size_t i = 0; i < c.train.size(); ++i) c.train[i].name = in.train_model_names[i];
  for (std::size_t i = 0; i < c.test.size(); ++i) c.test[i].name = in.test_model_names[i];
  std::vector<synth::Pose> poses;
  for (const synth::View& v : in.train) poses.push_back(v.pose);
  synth::mapping::PairSelectionOptions pairs;
  pairs.neighbours = options.neighbours;
  c.pairs = synth::mapping::select_pairs(poses, pairs);
  c.sift = options.sift;
  const ScratchDir scratch{fs::temp_directory_path() / ("sppnet-map-colmap-" + std::to_string(::getpid()))};
  c.work_dir = scratch.path.string();
  ColmapMapResult r = build_map_with_colmap(c, options.print);
  for (std::size_t i = 0; i < r.map.views.size(); ++i) r.map.views[i].name = in.train[i].name;
  for (std::size_t i = 0; i < in.test.size(); ++i) in.test[i].keypoints = std::move(r.test_keypoints[i]);
  counts.pairs = c.pairs.size();
  measure_map(r.map, counts);
  return std::move(r.map);
}

void print_summary(const MapOptions& options, const synth::Workspace& ws, const MapSummary& s,
                   const PoseGap& gap) {
  std::printf("mapped %s into %s\n", options.input.c_str(), options.output.c_str());
  for (const std::string& line : synth::describe_workspace(ws)) std::printf("%s\n", line.c_str());
  std::printf("image pairs matched: %zu (each training image with its %d nearest, views within 60 deg)\n", s.pairs,
              options.neighbours);
  if (options.colmap) {
    std::printf("built with: colmap feature_extractor, matches_importer, point_triangulator (known poses)\n");
  } else {
    std::printf("matches: %zu putative, %zu within %.0f px of the epipolar lines\n", s.putative_matches,
                s.verified_matches, synth::mapping::kEpipolarThresholdPx);
    std::printf("tracks: %zu (dropped, two keypoints of one view: %zu)\n", s.tracks, s.inconsistent_tracks);
  }
  std::printf("mean track length: %.2f\n", s.mean_track_length);
  std::printf("median reprojection error: %.3f px\n", s.median_reprojection_px);
  std::printf("list vs model poses: largest gap %.3g units, %.3g deg\n", gap.position, gap.rotation_deg);
  if (options.colmap) {
    std::printf("time: %.1f s\n", s.seconds);
  } else {
    std::printf("time: %.1f s (SIFT %.1f s, matching %.1f s, tracks and triangulation %.1f s)\n", s.seconds,
                s.sift_seconds, s.matching_seconds, s.triangulation_seconds);
  }
}

}  // namespace

MapSummary build_map(const MapOptions& options) {
  const synth::Clock::time_point start = synth::Clock::now();
  if (options.output.empty()) throw std::invalid_argument("no workspace given: -o WS");
  if (options.neighbours < 1) throw std::invalid_argument("--neighbours must be at least 1");
  // The target first (as `import` does), so a bad one costs no SIFT; leftovers of killed runs are cleaned.
  prepare_import_target(options.output, options.force, stderr);
  const fs::path dir(options.input);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw synth::FormatError::whole_file(options.input, "a scene folder", "no folder");

  const RenderInfo render = read_render_info(dir);
  MapInput in = read_input(dir);
  if (options.print && (in.gap.position > 1e-3 || in.gap.rotation_deg > 0.1)) {
    std::fprintf(stderr, "warning: the lists' poses differ from the model's by up to %.3g units and %.3g deg\n",
                 in.gap.position, in.gap.rotation_deg);
  }
  std::vector<synth::View> all = in.train;
  all.insert(all.end(), in.test.begin(), in.test.end());
  check_images(dir, all);

  synth::mapping::MapperCounts counts;
  double sift_seconds = 0;
  synth::Map map;
  if (options.colmap) {
    map = map_with_colmap(dir, in, options, counts);
  } else {
    const auto image_path = [&dir](const synth::View& v) { return (dir / v.name).string(); };
    const synth::Clock::time_point sift_start = synth::Clock::now();
    std::vector<std::vector<synth::Keypoint>> keypoints = synth::extract_sift_for_views(
        all, image_path, options.sift, options.print ? progress_bar("SIFT") : synth::ProgressFn{});
    for (std::size_t i = 0; i < in.train.size(); ++i) in.train[i].keypoints = std::move(keypoints[i]);
    for (std::size_t i = 0; i < in.test.size(); ++i) in.test[i].keypoints = std::move(keypoints[in.train.size() + i]);
    sift_seconds = synth::seconds_since(sift_start);

    synth::mapping::MapperOptions mapper;
    mapper.pairs.neighbours = options.neighbours;
    mapper.threads = options.sift.threads;
    map = synth::mapping::map_known_poses(std::move(in.train), mapper, &counts,
                                          options.print ? progress_bar("matching", "pairs") : synth::ProgressFn{});
  }
  if (options.print && !options.colmap) {
    std::fprintf(stderr, "tracks: %zu\npoints: %zu (%zu tracks too few views, %zu too small an angle)\n",
                 counts.tracks, counts.points, counts.rejected_few_views, counts.rejected_small_angle);
  }
  colour_points(dir, map, options.sift.threads);

  synth::Workspace ws;
  ws.scene.name = scene_name(dir);
  ws.scene.kind = !options.kind.empty() ? synth::parse_scene_kind(options.kind)
                                        : render.kind.value_or(synth::SceneKind::outdoor);
  ws.scene.grid = synth::default_grid(ws.scene.kind);
  ws.scene.intrinsics = in.camera;
  ws.scene.source = "map " + options.input;
  // COLMAP's own SIFT is recorded as a database's, so `localize` knows its keypoints are not sppnet's.
  ws.scene.features = options.colmap ? synth::kFeaturesColmapDatabase : synth::kFeaturesSift;
  ws.scene.max_features = options.colmap ? 0 : options.sift.max_features;
  ws.scene.metres_per_unit = render.metres_per_unit;
  ws.map = std::move(map);
  ws.test = std::move(in.test);
  synth::write_workspace(options.output, ws);

  MapSummary s;
  s.output = options.output;
  s.train_views = ws.map.views.size();
  s.test_views = ws.test.size();
  s.pairs = counts.pairs;
  s.putative_matches = counts.putative_matches;
  s.verified_matches = counts.verified_matches;
  s.tracks = counts.tracks;
  s.inconsistent_tracks = counts.inconsistent_tracks;
  s.points = counts.points;
  s.observations = counts.observations;
  s.mean_track_length = counts.mean_track_length;
  s.median_reprojection_px = counts.median_reprojection_px;
  s.sift_seconds = sift_seconds;
  s.matching_seconds = counts.matching_seconds;
  s.triangulation_seconds = counts.triangulation_seconds;
  s.seconds = synth::seconds_since(start);
  if (options.print) print_summary(options, ws, s, in.gap);
  return s;
}

void add_map_command(CLI::App& app) {
  auto* options = new MapOptions;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand(
      "map", "a workspace from images of known pose (sparse/ model, dataset_train/test.txt): SIFT, matching, triangulation");
  cmd->add_option("dir", options->input, "the scene folder (images/, sparse/, dataset_train.txt, dataset_test.txt)")
      ->required();
  cmd->add_option("-o,--output", options->output, "workspace folder to create (replaced if it is a workspace)")
      ->required();
  cmd->add_flag("--colmap", options->colmap,
                "build the map with COLMAP (on PATH): its SIFT, matching and point_triangulator with the known poses");
  cmd->add_flag("--force", options->force, "replace the workspace even if it holds models/, reports/ or synth.views");
  cmd->add_option("--kind", options->kind, "indoor or outdoor: sets the encoder's grid (16 or 32 cells a side) and the synthesis ranges (±0.25 m "
                  "about any axis, or ±2.5 m along the ground plane); default: render.json's, else outdoor")
      ->check(CLI::IsMember({"indoor", "outdoor"}));
  add_sift_options(cmd, options->sift, "SIFT features kept per image (0: all)");
  cmd->add_option("--neighbours", options->neighbours, "each training image is matched with its N nearest")
      ->check(CLI::Range(1, 1000));
  cmd->callback(as_bad_input<synth::FormatError>([options] { build_map(*options); }));
}

}  // namespace sppnet::apps
