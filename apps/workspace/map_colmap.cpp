#include "apps/workspace/map_colmap.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <unordered_map>

#include <sqlite3.h>

#include "synth/core/format_error.h"
#include "synth/io/colmap_database.h"
#include "synth/io/colmap_model.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

bool colmap_available() { return std::system("command -v colmap >/dev/null 2>&1") == 0; }

namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One COLMAP command, headless; its output goes to `log`, whose tail is the error when it fails.
void run_colmap(const std::string& args, const fs::path& log, bool print_progress, const char* stage) {
  if (print_progress) {
    std::fprintf(stderr, "colmap %s…\n", stage);
    std::fflush(stderr);
  }
  const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap " + args + " >" + quoted(log.string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0) {
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    throw std::runtime_error("colmap " + std::string(stage) + " failed (status " + std::to_string(status) +
                             "); the end of its log:\n" + text.substr(text.size() > 3000 ? text.size() - 3000 : 0));
  }
}

struct DatabaseImage {
  uint32_t image_id = 0, camera_id = 0;
};

// COLMAP numbers images and cameras as it extracts them; the known-pose model must use the same ids.
std::unordered_map<std::string, DatabaseImage> database_images(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw synth::FormatError::whole_file(path, "a COLMAP database", "a file SQLite cannot open");
  }
  sqlite3_stmt* stmt = nullptr;
  std::unordered_map<std::string, DatabaseImage> out;
  if (sqlite3_prepare_v2(db, "SELECT image_id, name, camera_id FROM images", -1, &stmt, nullptr) == SQLITE_OK) {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 1));
      out[name ? name : ""] = {static_cast<uint32_t>(sqlite3_column_int64(stmt, 0)),
                               static_cast<uint32_t>(sqlite3_column_int64(stmt, 2))};
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

// The input of point_triangulator: the known poses under the database's ids, no points.
void write_known_pose_model(const fs::path& dir, const std::vector<synth::View>& train,
                            const std::unordered_map<std::string, DatabaseImage>& ids, const std::string& database) {
  fs::create_directories(dir);
  const synth::Intrinsics& K = train.front().intrinsics;
  std::unordered_map<uint32_t, bool> cameras;
  std::ofstream images(dir / "images.txt");
  for (const synth::View& v : train) {
    const auto it = ids.find(v.name);
    if (it == ids.end()) {
      throw std::runtime_error(database + ": colmap feature_extractor did not register " + v.name);
    }
    cameras[it->second.camera_id] = true;
    const Eigen::Vector3d t = v.pose.translation();
    images << it->second.image_id << " " << exact(v.pose.q.w()) << " " << exact(v.pose.q.x()) << " "
           << exact(v.pose.q.y()) << " " << exact(v.pose.q.z()) << " " << exact(t.x()) << " " << exact(t.y()) << " "
           << exact(t.z()) << " " << it->second.camera_id << " " << v.name << "\n\n";
  }
  std::ofstream cams(dir / "cameras.txt");
  for (const auto& [id, used] : cameras) {
    cams << id << " PINHOLE " << K.width << " " << K.height << " " << exact(K.fx) << " " << exact(K.fy) << " "
         << exact(K.cx) << " " << exact(K.cy) << "\n";
  }
  std::ofstream(dir / "points3D.txt");
}

}  // namespace

ColmapMapResult build_map_with_colmap(const ColmapMapInput& in, bool print_progress) {
  if (!colmap_available()) {
    throw std::invalid_argument("--colmap: colmap is not on PATH (Debian: apt-get install colmap)");
  }
  if (in.train.empty()) throw std::invalid_argument("--colmap: no training images");
  const synth::Intrinsics& K = in.train.front().intrinsics;
  for (const auto* list : {&in.train, &in.test}) {
    for (const synth::View& v : *list) {
      if (v.intrinsics.k1 != 0 || v.intrinsics.k2 != 0 || !(v.intrinsics == K)) {
        throw std::invalid_argument("--colmap: one PINHOLE camera for every image is supported; " + v.name +
                                    " has another or a distorted one");
      }
    }
  }
  const fs::path work(in.work_dir);
  fs::create_directories(work);
  const std::string db = (work / "database.db").string();
  const fs::path log = work / "colmap.log";
  const int threads = in.sift.threads > 0 ? in.sift.threads : -1;  // COLMAP's −1: every core
  {
    std::ofstream names(work / "images.txt");
    for (const auto* list : {&in.train, &in.test}) {
      for (const synth::View& v : *list) names << v.name << "\n";
    }
    std::ofstream pairs(work / "pairs.txt");
    for (const synth::mapping::ImagePair& p : in.pairs) pairs << in.train[p.a].name << " " << in.train[p.b].name << "\n";
  }
  const int max_features = in.sift.max_features > 0 ? in.sift.max_features : 1 << 20;
  run_colmap("feature_extractor --database_path " + quoted(db) + " --image_path " + quoted(in.images_dir) +
                 " --image_list_path " + quoted((work / "images.txt").string()) +
                 " --ImageReader.single_camera 1 --ImageReader.camera_model PINHOLE --ImageReader.camera_params " +
                 quoted(exact(K.fx) + "," + exact(K.fy) + "," + exact(K.cx) + "," + exact(K.cy)) +
                 " --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads " + std::to_string(threads) +
                 " --SiftExtraction.max_num_features " + std::to_string(max_features),
             log, print_progress, "feature_extractor");
  run_colmap("matches_importer --database_path " + quoted(db) + " --match_list_path " +
                 quoted((work / "pairs.txt").string()) +
                 " --match_type pairs --SiftMatching.use_gpu 0 --SiftMatching.num_threads " + std::to_string(threads),
             log, print_progress, "matches_importer");
  const fs::path known = work / "known", triangulated = work / "triangulated";
  write_known_pose_model(known, in.train, database_images(db), db);
  fs::create_directories(triangulated);
  // Poses are the given ones (point_triangulator holds them fixed); the camera is known too, so no refinement.
  run_colmap("point_triangulator --database_path " + quoted(db) + " --image_path " + quoted(in.images_dir) +
                 " --input_path " + quoted(known.string()) + " --output_path " + quoted(triangulated.string()) +
                 " --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0"
                 " --Mapper.ba_refine_extra_params 0 --Mapper.num_threads " + std::to_string(threads),
             log, print_progress, "point_triangulator");

  const auto features = synth::io::read_colmap_database(db);
  synth::Map model = synth::io::read_colmap(triangulated.string());
  synth::io::apply_colmap_database(model, features, db);

  // Back to the training order; points keep only the training views (all of them are).
  std::unordered_map<std::string, uint32_t> index;
  for (uint32_t i = 0; i < in.train.size(); ++i) index.emplace(in.train[i].name, i);
  std::vector<uint32_t> model_to_train(model.views.size());
  ColmapMapResult out;
  out.map.views = in.train;
  for (std::size_t j = 0; j < model.views.size(); ++j) {
    const auto it = index.find(model.views[j].name);
    if (it == index.end()) throw std::runtime_error("colmap point_triangulator wrote an unknown image " + model.views[j].name);
    model_to_train[j] = it->second;
    out.map.views[it->second].keypoints = model.views[j].keypoints;
  }
  for (synth::View& v : out.map.views) {
    if (v.keypoints.empty()) {
      const auto f = features.find(v.name);
      if (f != features.end()) v.keypoints = f->second;
    }
  }
  for (synth::MapPoint& p : model.points) {
    for (synth::Observation& o : p.track) o.view = model_to_train[o.view];
    if (p.track.size() >= 2) out.map.points.push_back(std::move(p));
  }
  for (const synth::View& v : in.test) {
    const auto f = features.find(v.name);
    if (f == features.end()) throw std::runtime_error(db + ": colmap feature_extractor did not register " + v.name);
    out.test_keypoints.push_back(f->second);
  }
  return out;
}

}  // namespace sppnet::apps
