#pragma once
// Writes a COLMAP-shaped database.db (the tables and columns sppnet reads) for tests.
#include <cstring>
#include <string>
#include <vector>

#include <sqlite3.h>

namespace sppnet::test {

struct DbImage {
  int64_t id;
  std::string name;
  int cols;                         // 2, 4 or 6
  std::vector<float> keypoints;     // rows × cols
  std::vector<unsigned char> descriptors;  // rows × 128
};

inline void write_colmap_database(const std::string& path, const std::vector<DbImage>& images) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db,
               "CREATE TABLE images (image_id INTEGER PRIMARY KEY, name TEXT UNIQUE, camera_id INTEGER);"
               "CREATE TABLE keypoints (image_id INTEGER PRIMARY KEY, rows INTEGER, cols INTEGER, data BLOB);"
               "CREATE TABLE descriptors (image_id INTEGER PRIMARY KEY, rows INTEGER, cols INTEGER, data BLOB);",
               nullptr, nullptr, nullptr);
  for (const DbImage& im : images) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, "INSERT INTO images VALUES (?, ?, 1)", -1, &s, nullptr);
    sqlite3_bind_int64(s, 1, im.id);
    sqlite3_bind_text(s, 2, im.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_step(s);
    sqlite3_finalize(s);
    auto blob = [&](const char* sql, int64_t rows, int64_t cols, const void* data, std::size_t bytes) {
      sqlite3_prepare_v2(db, sql, -1, &s, nullptr);
      sqlite3_bind_int64(s, 1, im.id);
      sqlite3_bind_int64(s, 2, rows);
      sqlite3_bind_int64(s, 3, cols);
      sqlite3_bind_blob(s, 4, data, static_cast<int>(bytes), SQLITE_TRANSIENT);
      sqlite3_step(s);
      sqlite3_finalize(s);
    };
    const int64_t rows = im.cols ? static_cast<int64_t>(im.keypoints.size()) / im.cols : 0;
    blob("INSERT INTO keypoints VALUES (?, ?, ?, ?)", rows, im.cols, im.keypoints.data(), im.keypoints.size() * 4);
    blob("INSERT INTO descriptors VALUES (?, ?, ?, ?)", static_cast<int64_t>(im.descriptors.size() / 128), 128,
         im.descriptors.data(), im.descriptors.size());
  }
  sqlite3_close(db);
}

}  // namespace sppnet::test
