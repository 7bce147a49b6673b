// COLMAP database.db: keypoints in each column layout with their descriptors, and the checks that tie a
// database to its model.
#include <cmath>

#include <gtest/gtest.h>

#include <sqlite3.h>

#include "tests/support/colmap_db_writer.h"
#include "synth/io/colmap_database.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth::io {
namespace {

using test::DbImage;
using test::expect_format_error;
using test::TempDir;

std::vector<unsigned char> descriptors(int rows, int seed) {
  std::vector<unsigned char> d(static_cast<std::size_t>(rows) * 128);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<unsigned char>((i * 7 + seed) % 251);
  return d;
}

TEST(ColmapDatabase, ReadsEveryColumnLayout) {
  TempDir dir;
  const float th = 0.5f, s = 3.f;
  test::write_colmap_database(
      dir.file("database.db"),
      {DbImage{1, "a.jpg", 2, {10.5f, 20.25f, 30, 40}, descriptors(2, 1)},
       DbImage{2, "b.jpg", 4, {1, 2, 2.5f, -1.25f}, descriptors(1, 2)},
       DbImage{3, "c.jpg", 6, {5, 6, s * std::cos(th), -s * std::sin(th), s * std::sin(th), s * std::cos(th)},
               descriptors(1, 3)}});
  const auto f = read_colmap_database(dir.file("database.db"));
  ASSERT_EQ(f.size(), 3u);
  const auto& a = f.at("a.jpg");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].x, 10.5);
  EXPECT_EQ(a[0].y, 20.25);
  EXPECT_EQ(a[1].scale, 0);
  EXPECT_EQ(a[1].descriptor[0], descriptors(2, 1)[128]);
  EXPECT_EQ(f.at("b.jpg")[0].scale, 2.5);
  EXPECT_EQ(f.at("b.jpg")[0].orientation, -1.25);
  EXPECT_NEAR(f.at("c.jpg")[0].scale, 3, 1e-6);
  EXPECT_NEAR(f.at("c.jpg")[0].orientation, 0.5, 1e-6);
}

TEST(ColmapDatabase, BadRecordsNameTheImage) {
  TempDir dir;
  test::write_colmap_database(dir.file("cols.db"), {DbImage{4, "x.jpg", 3, {1, 2, 3}, descriptors(1, 0)}});
  FormatError e = expect_format_error([&] { read_colmap_database(dir.file("cols.db")); });
  EXPECT_EQ(e.location(), "image 4 (x.jpg)");
  EXPECT_EQ(e.found(), "3");
  test::write_colmap_database(dir.file("desc.db"), {DbImage{4, "x.jpg", 2, {1, 2, 3, 4}, descriptors(1, 0)}});
  e = expect_format_error([&] { read_colmap_database(dir.file("desc.db")); });
  EXPECT_NE(e.expected().find("2 × 128"), std::string::npos) << e.what();
  // A row count so large that rows × cols × 4 wraps round to the blob's size is refused, not allocated.
  test::write_colmap_database(dir.file("huge.db"), {DbImage{4, "x.jpg", 4, {1, 2, 3, 4}, descriptors(1, 0)}});
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(dir.file("huge.db").c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE keypoints SET rows = 4611686018427387905, data = x'00000000'", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  e = expect_format_error([&] { read_colmap_database(dir.file("huge.db")); });
  EXPECT_EQ(e.location(), "image 4 (x.jpg)");
  dir.write("junk.db", "this is not SQLite");
  EXPECT_EQ(expect_format_error([&] { read_colmap_database(dir.file("junk.db")); }).file(), dir.file("junk.db"));
}

TEST(ColmapDatabase, AppliedToItsModel) {
  TempDir dir;
  test::write_colmap_database(dir.file("database.db"), {DbImage{1, "a.jpg", 2, {10.5f, 20.25f, 30, 40}, descriptors(2, 1)}});
  const auto f = read_colmap_database(dir.file("database.db"));
  Map m;
  m.views.resize(1);
  m.views[0].name = "a.jpg";
  m.views[0].keypoints.resize(2);
  m.views[0].keypoints[0].x = 10.5;
  m.views[0].keypoints[0].y = 20.25;
  m.views[0].keypoints[1].x = 30.001;
  m.views[0].keypoints[1].y = 40;
  Map good = m;
  apply_colmap_database(good, f, "database.db");
  EXPECT_EQ(good.views[0].keypoints, f.at("a.jpg"));

  Map moved = m;
  moved.views[0].keypoints[1].x = 31;
  EXPECT_EQ(expect_format_error([&] { apply_colmap_database(moved, f, "database.db"); }).location(),
            "image a.jpg, keypoint 1");
  Map fewer = m;
  fewer.views[0].keypoints.pop_back();
  expect_format_error([&] { apply_colmap_database(fewer, f, "database.db"); });
  Map other = m;
  other.views[0].name = "b.jpg";
  expect_format_error([&] { apply_colmap_database(other, f, "database.db"); });
}

}  // namespace
}  // namespace sppnet::synth::io
