#include "synth/io/workspace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "synth/core/atomic_write.h"
#include "synth/core/format_error.h"
#include "synth/io/map_store.h"
#include "synth/io/view_store.h"

namespace sppnet::synth {

namespace fs = std::filesystem;
using nlohmann::json;

int default_grid(SceneKind kind) { return kind == SceneKind::indoor ? 16 : 32; }
const char* scene_kind_name(SceneKind kind) { return kind == SceneKind::indoor ? "indoor" : "outdoor"; }

SceneKind parse_scene_kind(const std::string& name) {
  if (name == "indoor") return SceneKind::indoor;
  if (name == "outdoor") return SceneKind::outdoor;
  throw std::invalid_argument("expected a scene kind indoor or outdoor, found \"" + name + "\"");
}

namespace {

json intrinsics_json(const Intrinsics& K) {
  return {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx},
          {"cy", K.cy},       {"k1", K.k1},         {"k2", K.k2}};
}

json scene_json(const Workspace& ws) {
  const WorkspaceCounts n = count_workspace(ws);
  json j = {{"format", "sppnet-scene"},
          {"version", kSceneFormatVersion},
          {"name", ws.scene.name},
          {"kind", scene_kind_name(ws.scene.kind)},
          {"grid", ws.scene.grid},
          {"intrinsics", intrinsics_json(ws.scene.intrinsics)},
          {"source", ws.scene.source},
          {"features", {{"extractor", ws.scene.features}, {"max_features", ws.scene.max_features}}},
          {"metres_per_unit", ws.scene.metres_per_unit},
          {"files", {{"map", kMapFile}, {"train", kTrainViewsFile}, {"test", kTestViewsFile}}},
          // Informative only; the stores are the truth.
          {"counts", {{"points", n.points}, {"observations", n.observations}, {"train_views", n.train_views},
                      {"test_views", n.test_views}}}};
  if (!ws.scene.synthesis.empty()) j["synthesis"] = json::parse(ws.scene.synthesis);
  return j;
}

SceneInfo parse_scene_json(const std::string& path) {
  if (const std::string kind = non_regular_kind(path); !kind.empty())
    throw FormatError::whole_file(path, "a readable scene description", kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError::whole_file(path, "a readable scene description", "none (missing or unreadable)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw FormatError::at_record(path, "byte " + std::to_string(e.byte), "JSON", e.what());
  }
  SceneInfo s;
  try {
    if (j.at("format").get<std::string>() != "sppnet-scene") {
      throw FormatError::whole_file(path, "\"format\": \"sppnet-scene\"", j.at("format").dump());
    }
    if (j.at("version").get<int>() != kSceneFormatVersion) {
      throw FormatError::whole_file(path, "scene version " + std::to_string(kSceneFormatVersion),
                                    j.at("version").dump());
    }
    s.name = j.at("name").get<std::string>();
    s.kind = parse_scene_kind(j.at("kind").get<std::string>());
    // Every number checked as what it stands for: a width of −320 or a count past int is a damaged file, not a
    // camera (nlohmann's get<int> would wrap 10^12 round to a negative int without a word).
    auto whole = [&](const json& from, const char* key, int64_t lo, int64_t hi) {
      const json& v = from.at(key);
      if (!v.is_number_integer() || v.get<int64_t>() < lo || (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(hi)) ||
          v.get<int64_t>() > hi) {
        throw FormatError::whole_file(path, std::string(key) + " a whole number in [" + std::to_string(lo) + ", " +
                                                std::to_string(hi) + "]",
                                      v.dump());
      }
      return int(v.get<int64_t>());
    };
    auto real = [&](const json& from, const char* key, bool positive) {
      const json& v = from.at(key);
      const double x = v.is_number() ? v.get<double>() : NAN;
      if (!std::isfinite(x) || (positive && !(x > 0))) {
        throw FormatError::whole_file(path, std::string(key) + (positive ? " a positive number" : " a finite number"),
                                      v.dump());
      }
      return x;
    };
    s.grid = whole(j, "grid", 16, 32);
    if (s.grid != 16 && s.grid != 32) throw FormatError::whole_file(path, "grid 16 or 32", std::to_string(s.grid));
    const json& k = j.at("intrinsics");
    Intrinsics& K = s.intrinsics;
    K.width = whole(k, "width", 1, 1 << 16);
    K.height = whole(k, "height", 1, 1 << 16);
    K.fx = real(k, "fx", true);
    K.fy = real(k, "fy", true);
    K.cx = real(k, "cx", false);
    K.cy = real(k, "cy", false);
    K.k1 = real(k, "k1", false);
    K.k2 = real(k, "k2", false);
    s.source = j.value("source", "");
    if (j.contains("features")) {
      const json& f = j.at("features");
      s.features = f.at("extractor").get<std::string>();
      s.max_features = whole(f, "max_features", 0, INT32_MAX);
      if (s.features != kFeaturesSift && s.features != kFeaturesColmapDatabase)
        throw FormatError::whole_file(path, std::string("features extractor \"") + kFeaturesSift + "\" or \"" +
                                                kFeaturesColmapDatabase + "\"",
                                      f.at("extractor").dump());
    }
    s.metres_per_unit = j.value("metres_per_unit", 1.0);
    if (!(s.metres_per_unit > 0) || !std::isfinite(s.metres_per_unit)) {
      throw FormatError::whole_file(path, "metres_per_unit > 0", j.at("metres_per_unit").dump());
    }
    if (j.contains("synthesis")) s.synthesis = j.at("synthesis").dump();
  } catch (const json::exception& e) {
    throw FormatError::whole_file(path, "the scene fields (name, kind, grid, intrinsics)", e.what());
  } catch (const std::invalid_argument& e) {
    throw FormatError::whole_file(path, "kind indoor or outdoor", j.at("kind").dump());
  }
  return s;
}

bool is_workspace(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / kSceneFile, ec);
}

bool is_empty_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::is_empty(dir, ec);
}

}  // namespace

void write_workspace(const std::string& dir, const Workspace& ws) {
  const fs::path target = fs::path(dir).lexically_normal();
  const fs::path name = target.has_filename() ? target : target.parent_path();
  std::error_code ec;
  if (fs::exists(name, ec) && !is_workspace(name) && !is_empty_folder(name)) {
    throw FormatError::whole_file(name.string(), "a new folder, an empty one or a workspace to replace",
                                  "an existing folder or file that is not a workspace");
  }
  const fs::path temp = temporary_sibling(name);
  fs::remove_all(temp, ec);
  if (!fs::create_directories(temp, ec) && ec) {
    throw FormatError::whole_file(temp.string(), "a folder that can be created", ec.message());
  }
  try {
    write_map_points((temp / kMapFile).string(), ws.map.points);
    write_view_store((temp / kTrainViewsFile).string(), ws.map.views);
    write_view_store((temp / kTestViewsFile).string(), ws.test);
    const std::string text = scene_json(ws).dump(2) + "\n";
    write_file_atomically((temp / kSceneFile).string(), text);
    replace_folder(temp, name);  // an old workspace is replaced only once the new one is complete
  } catch (...) {
    fs::remove_all(temp, ec);
    throw;
  }
}

void write_scene_info(const std::string& dir, const Workspace& ws) {
  if (!is_workspace(fs::path(dir))) throw FormatError::whole_file(dir, "a workspace folder (with scene.json)", "none");
  const std::string text = scene_json(ws).dump(2) + "\n";
  write_file_atomically((fs::path(dir) / kSceneFile).string(), text);
}

SceneInfo read_scene_info(const std::string& dir) {
  const fs::path d(dir);
  if (!is_workspace(d)) throw FormatError::whole_file(dir, "a workspace folder (with scene.json)", "none");
  return parse_scene_json((d / kSceneFile).string());
}

Workspace read_workspace(const std::string& dir) {
  const fs::path d(dir);
  Workspace ws;
  ws.scene = read_scene_info(dir);
  const std::string map_path = (d / kMapFile).string();
  ws.map.points = read_map_points(map_path);
  ws.map.views = read_view_store((d / kTrainViewsFile).string());
  ws.test = read_view_store((d / kTestViewsFile).string());
  check_map_references(ws.map.points, ws.map.views, map_path);
  return ws;
}

WorkspaceCounts count_workspace(const Workspace& ws) {
  WorkspaceCounts n;
  n.points = ws.map.points.size();
  for (const MapPoint& p : ws.map.points) n.observations += p.track.size();
  n.train_views = ws.map.views.size();
  n.test_views = ws.test.size();
  std::vector<const Intrinsics*> cameras;
  auto visit = [&](const View& v, std::size_t& keypoints) {
    keypoints += v.keypoints.size();
    const bool described = std::any_of(v.keypoints.begin(), v.keypoints.end(), [](const Keypoint& k) {
      return std::any_of(k.descriptor.begin(), k.descriptor.end(), [](uint8_t b) { return b != 0; });
    });
    n.views_with_descriptors += described;
    if (std::none_of(cameras.begin(), cameras.end(), [&](const Intrinsics* K) { return *K == v.intrinsics; })) {
      cameras.push_back(&v.intrinsics);
    }
  };
  for (const View& v : ws.map.views) visit(v, n.train_keypoints);
  for (const View& v : ws.test) visit(v, n.test_keypoints);
  n.cameras = cameras.size();
  return n;
}

std::vector<std::string> describe_workspace(const Workspace& ws) {
  const WorkspaceCounts n = count_workspace(ws);
  auto per_view = [](std::size_t keypoints, std::size_t views) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", views ? double(keypoints) / double(views) : 0.0);
    return std::string(buf);
  };
  return {"scene: " + ws.scene.name,
          "kind: " + std::string(scene_kind_name(ws.scene.kind)),
          "grid: " + std::to_string(ws.scene.grid),
          "cameras: " + std::to_string(n.cameras),
          "points: " + std::to_string(n.points),
          "observations: " + std::to_string(n.observations),
          "train views: " + std::to_string(n.train_views),
          "test views: " + std::to_string(n.test_views),
          "keypoints per train view: " + per_view(n.train_keypoints, n.train_views),
          "keypoints per test view: " + per_view(n.test_keypoints, n.test_views),
          "views with descriptors: " + std::to_string(n.views_with_descriptors)};
}

}  // namespace sppnet::synth
