// View stores and map files: bit-exact round trips, and every kind of damage refused with the file named.
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "synth/io/map_store.h"
#include "synth/io/view_store.h"
#include "tests/support/temp_dir.h"
#include "workspace_fixture.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

std::vector<View> some_views() {
  std::mt19937 rng(7);
  std::vector<View> views;
  views.push_back(test::random_view(rng, "seq1/frame00001.png", 5));
  views.push_back(test::random_view(rng, "seq1/frame 2 with spaces.png", 0));
  views.push_back(test::random_view(rng, "seq2/ü.png", 3));
  views[0].train = true;
  views[2].test = true;
  views[1].synthetic = true;
  views[1].pose.c.x() = -0.0;  // signed zero must survive
  return views;
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

TEST(ViewStore, RoundTripIsBitExact) {
  TempDir dir;
  const auto views = some_views();
  const std::string path = dir.file("train.views");
  write_view_store(path, views);
  const auto back = read_view_store(path);
  ASSERT_EQ(back.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) EXPECT_EQ(back[i], views[i]) << views[i].name;
  EXPECT_TRUE(std::signbit(back[1].pose.c.x()));
  // Writing what was read gives the same bytes.
  write_view_store(dir.file("again.views"), back);
  EXPECT_EQ(read_bytes(path), read_bytes(dir.file("again.views")));
}

TEST(ViewStore, EmptyStore) {
  TempDir dir;
  write_view_store(dir.file("e.views"), {});
  EXPECT_TRUE(read_view_store(dir.file("e.views")).empty());
}

TEST(ViewStore, WriteLeavesNoTemporaryFiles) {
  TempDir dir;
  write_view_store(dir.file("a.views"), some_views());
  write_view_store(dir.file("a.views"), some_views());  // replacing works too
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(ViewStore, EveryFlippedByteIsRefused) {
  TempDir dir;
  const std::string path = dir.file("v.views");
  write_view_store(path, some_views());
  const auto good = read_bytes(path);
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    write_bytes(path, bad);
    const FormatError e = expect_format_error([&] { read_view_store(path); });
    EXPECT_EQ(e.file(), path) << "byte " << i;
  }
  // Flips in the payload are caught by the checksum in particular.
  auto bad = good;
  bad[40] = static_cast<char>(bad[40] ^ 1);
  write_bytes(path, bad);
  EXPECT_NE(std::string(expect_format_error([&] { read_view_store(path); }).what()).find("checksum"),
            std::string::npos);
}

TEST(ViewStore, EveryTruncationIsRefused) {
  TempDir dir;
  const std::string path = dir.file("v.views");
  write_view_store(path, some_views());
  const auto good = read_bytes(path);
  for (std::size_t n = 0; n < good.size(); ++n) {
    write_bytes(path, std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    const FormatError e = expect_format_error([&] { read_view_store(path); });
    EXPECT_EQ(e.file(), path) << n << " bytes";
    if (n >= 16) {
      EXPECT_NE(e.found().find("truncated"), std::string::npos) << e.what();
    }
  }
}

TEST(ViewStore, WrongMagicAndVersion) {
  TempDir dir;
  const std::string path = dir.file("v.views");
  write_map_points(path, {});  // a map file is not a view store
  EXPECT_NE(expect_format_error([&] { read_view_store(path); }).expected().find("SPPV"), std::string::npos);
  write_view_store(path, {});
  auto b = read_bytes(path);
  b[4] = 2;  // version 2
  write_bytes(path, b);
  const FormatError e = expect_format_error([&] { read_view_store(path); });
  EXPECT_EQ(e.found(), "version 2");
  EXPECT_NE(expect_format_error([&] { read_view_store(dir.file("missing.views")); }).found().find("missing"),
            std::string::npos);
}

std::vector<MapPoint> some_points() {
  std::vector<MapPoint> points(3);
  points[0].xyz = {0.1, -2.5, 1e-300};
  points[0].rgb = {1, 2, 255};
  points[0].track = {{0, 4}, {2, 1}};
  points[1].xyz = {1.0 / 3, 7, -0.0};
  points[2].track = {{1, 0}};
  return points;
}

TEST(MapStore, RoundTripIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("map.bin");
  write_map_points(path, some_points());
  EXPECT_EQ(read_map_points(path), some_points());
}

TEST(MapStore, DamageIsRefused) {
  TempDir dir;
  const std::string path = dir.file("map.bin");
  write_map_points(path, some_points());
  const auto good = read_bytes(path);
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x80);
    write_bytes(path, bad);
    EXPECT_EQ(expect_format_error([&] { read_map_points(path); }).file(), path) << "byte " << i;
    write_bytes(path, std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(i)));
    EXPECT_EQ(expect_format_error([&] { read_map_points(path); }).file(), path) << i << " bytes";
  }
}

TEST(MapStore, ReferencesAreChecked) {
  std::mt19937 rng(1);
  std::vector<View> views{test::random_view(rng, "a", 5), test::random_view(rng, "b", 1),
                          test::random_view(rng, "c", 2)};
  EXPECT_NO_THROW(check_map_references(some_points(), views, "map.bin"));
  views[2].keypoints.resize(1);  // point 1's observation (2, 1) now names a keypoint that is not there
  const FormatError e = expect_format_error([&] { check_map_references(some_points(), views, "map.bin"); });
  EXPECT_EQ(e.location(), "point 1 of 3");
  views.pop_back();
  EXPECT_NE(expect_format_error([&] { check_map_references(some_points(), views, "map.bin"); })
                .expected()
                .find("view indices below 2"),
            std::string::npos);
}

}  // namespace
}  // namespace sppnet::synth
