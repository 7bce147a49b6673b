#include "synth/io/colmap_database.h"

#include <cmath>
#include <cstring>
#include <memory>

#include <sqlite3.h>

#include "synth/core/conventions.h"
#include "synth/core/format_error.h"

namespace sppnet::synth::io {

namespace {

constexpr double kPositionTolerancePx = 0.01;

struct Database {
  sqlite3* db = nullptr;
  ~Database() { sqlite3_close(db); }
};

struct Statement {
  sqlite3_stmt* stmt = nullptr;
  ~Statement() { sqlite3_finalize(stmt); }
};

struct Blob {
  int64_t rows = 0, cols = 0;
  std::vector<unsigned char> data;
};

// Every row of `sql` (image_id, rows, cols, data) by image id.
std::unordered_map<int64_t, Blob> read_blobs(Database& d, const std::string& path, const char* table) {
  Statement s;
  const std::string sql = std::string("SELECT image_id, rows, cols, data FROM ") + table;
  if (sqlite3_prepare_v2(d.db, sql.c_str(), -1, &s.stmt, nullptr) != SQLITE_OK) {
    throw FormatError::whole_file(path, std::string("a COLMAP database with a ") + table + " table",
                                  sqlite3_errmsg(d.db));
  }
  std::unordered_map<int64_t, Blob> out;
  int rc;
  while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW) {
    const int64_t id = sqlite3_column_int64(s.stmt, 0);
    Blob b;
    b.rows = sqlite3_column_int64(s.stmt, 1);
    b.cols = sqlite3_column_int64(s.stmt, 2);
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(s.stmt, 3));
    b.data.assign(p, p + sqlite3_column_bytes(s.stmt, 3));
    out.emplace(id, std::move(b));
  }
  if (rc != SQLITE_DONE) throw FormatError::whole_file(path, std::string("a readable ") + table + " table", sqlite3_errmsg(d.db));
  return out;
}

std::vector<Keypoint> decode_keypoints(const Blob& k, const std::string& path, const std::string& record) {
  auto fail = [&](const std::string& expected, const std::string& found) {
    throw FormatError::at_record(path, record, expected, found);
  };
  if (k.cols != 2 && k.cols != 4 && k.cols != 6) fail("keypoints with 2, 4 or 6 columns", std::to_string(k.cols));
  // rows·cols·4 compared without overflow: a huge row count must not wrap round to the blob's size.
  if (k.rows < 0 || uint64_t(k.rows) > uint64_t(k.data.size()) / (uint64_t(k.cols) * 4) ||
      static_cast<uint64_t>(k.data.size()) != uint64_t(k.rows) * uint64_t(k.cols) * 4) {
    fail(std::to_string(k.rows) + " × " + std::to_string(k.cols) + " float32 keypoint values",
         std::to_string(k.data.size()) + " bytes");
  }
  std::vector<Keypoint> out(static_cast<std::size_t>(k.rows));
  for (std::size_t i = 0; i < out.size(); ++i) {
    float v[6] = {};
    std::memcpy(v, k.data.data() + i * static_cast<std::size_t>(k.cols) * 4, static_cast<std::size_t>(k.cols) * 4);
    for (int c = 0; c < k.cols; ++c) {
      if (!std::isfinite(v[c])) fail("finite keypoint values", "keypoint " + std::to_string(i) + " is not");
    }
    Keypoint& p = out[i];
    p.x = v[0];
    p.y = v[1];
    if (k.cols == 4) {
      p.scale = v[2];
      p.orientation = v[3];
    } else if (k.cols == 6) {
      p.scale = colmap_affine_to_scale(v[2], v[3], v[4], v[5]);
      p.orientation = colmap_affine_to_orientation(v[2], v[4]);
    }
  }
  return out;
}

}  // namespace

std::unordered_map<std::string, std::vector<Keypoint>> read_colmap_database(const std::string& path) {
  Database d;
  if (sqlite3_open_v2(path.c_str(), &d.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    throw FormatError::whole_file(path, "a readable SQLite database", d.db ? sqlite3_errmsg(d.db) : "none");
  }
  std::unordered_map<int64_t, std::string> names;
  {
    Statement s;
    if (sqlite3_prepare_v2(d.db, "SELECT image_id, name FROM images", -1, &s.stmt, nullptr) != SQLITE_OK) {
      throw FormatError::whole_file(path, "a COLMAP database with an images table", sqlite3_errmsg(d.db));
    }
    while (sqlite3_step(s.stmt) == SQLITE_ROW) {
      const auto* name = sqlite3_column_text(s.stmt, 1);
      names.emplace(sqlite3_column_int64(s.stmt, 0), name ? reinterpret_cast<const char*>(name) : "");
    }
  }
  const auto keypoints = read_blobs(d, path, "keypoints");
  const auto descriptors = read_blobs(d, path, "descriptors");

  std::unordered_map<std::string, std::vector<Keypoint>> out;
  for (const auto& [id, name] : names) {
    const std::string record = "image " + std::to_string(id) + " (" + name + ")";
    const auto k = keypoints.find(id);
    if (k == keypoints.end()) continue;  // an image without features takes part in no model
    std::vector<Keypoint> points = decode_keypoints(k->second, path, record);
    const auto dsc = descriptors.find(id);
    if (dsc == descriptors.end()) throw FormatError::at_record(path, record, "descriptors for its keypoints", "none");
    const Blob& b = dsc->second;
    if (b.rows != k->second.rows || b.cols != 128 || b.rows < 0 || uint64_t(b.rows) > b.data.size() / 128 ||
        b.data.size() != static_cast<std::size_t>(b.rows) * 128) {
      throw FormatError::at_record(path, record, std::to_string(k->second.rows) + " × 128 uint8 descriptors",
                                   std::to_string(b.rows) + " × " + std::to_string(b.cols) + " in " +
                                       std::to_string(b.data.size()) + " bytes");
    }
    for (std::size_t i = 0; i < points.size(); ++i) std::memcpy(points[i].descriptor.data(), &b.data[i * 128], 128);
    out.emplace(name, std::move(points));
  }
  return out;
}

void apply_colmap_database(Map& map, const std::unordered_map<std::string, std::vector<Keypoint>>& features,
                           const std::string& path) {
  for (View& v : map.views) {
    const auto f = features.find(v.name);
    const std::string record = "image " + v.name;
    if (f == features.end()) throw FormatError::at_record(path, record, "keypoints for a model image", "none");
    if (f->second.size() != v.keypoints.size()) {
      throw FormatError::at_record(path, record,
                                   std::to_string(v.keypoints.size()) + " keypoints (the model's points2D)",
                                   std::to_string(f->second.size()));
    }
    for (std::size_t i = 0; i < v.keypoints.size(); ++i) {
      const double dx = f->second[i].x - v.keypoints[i].x, dy = f->second[i].y - v.keypoints[i].y;
      if (std::hypot(dx, dy) > kPositionTolerancePx) {
        throw FormatError::at_record(path, record + ", keypoint " + std::to_string(i),
                                     "the model's point2D position", std::to_string(f->second[i].x) + " " +
                                                                          std::to_string(f->second[i].y));
      }
    }
    v.keypoints = f->second;
  }
}

}  // namespace sppnet::synth::io
