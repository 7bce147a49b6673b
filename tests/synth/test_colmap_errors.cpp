// COLMAP import of bad models: every failure is a FormatError naming the file and the line or record.
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "tests/support/colmap_writer.h"
#include "synth/io/colmap_model.h"
#include "synth/io/dataset_names.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Replace line `n` (1-based) of a text file.
void replace_line(const std::string& path, int n, const std::string& text) {
  const std::string s = slurp(path);
  std::string out;
  int line = 1;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t end = s.find('\n', pos);
    const std::string cur = s.substr(pos, end - pos);
    out += (line == n ? text : cur) + "\n";
    pos = end == std::string::npos ? s.size() : end + 1;
    ++line;
  }
  std::ofstream(path, std::ios::binary) << out;
}

std::string what_of(const FormatError& e) { return e.what(); }

// Text layout of small_colmap_model: cameras.txt lines 4-5; images.txt image lines 5, 7, 9 (points on 6, 8, 10);
// points3D.txt lines 4-6.
struct TextCase {
  const char* label;
  const char* file;
  int line;
  std::string text;
  std::string location;  // expected line in the error
  std::string fragment;
};
void PrintTo(const TextCase& c, std::ostream* os) { *os << c.label; }

class ColmapTextBad : public ::testing::TestWithParam<TextCase> {};

TEST_P(ColmapTextBad, RaisesFormatErrorNamingFileAndLine) {
  const TextCase& c = GetParam();
  TempDir dir;
  test::write_colmap_text(test::small_colmap_model(), dir.path());
  replace_line(dir.file(c.file), c.line, c.text);
  const auto e = expect_format_error([&] { io::read_colmap(dir.path()); });
  EXPECT_EQ(e.file(), dir.file(c.file)) << what_of(e);
  EXPECT_EQ(e.location(), c.location) << what_of(e);
  EXPECT_NE(what_of(e).find(std::string(c.file) + ":" + c.location + ": expected"), std::string::npos) << what_of(e);
  EXPECT_NE(what_of(e).find(c.fragment), std::string::npos) << what_of(e);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ColmapTextBad,
    ::testing::Values(
        TextCase{"unknown_model", "cameras.txt", 5, "2 PINHOLISH 800 600 1 2 3 4", "5", "a COLMAP camera model"},
        TextCase{"param_count", "cameras.txt", 5, "2 PINHOLE 800 600 1 2 3", "5", "4 parameters for PINHOLE"},
        TextCase{"nan_param", "cameras.txt", 5, "2 PINHOLE 800 600 nan 2 3 4", "5", "a camera parameter"},
        TextCase{"fisheye", "cameras.txt", 5, "2 OPENCV_FISHEYE 800 600 1 2 3 4 0 0 0 0", "5", "supported camera"},
        TextCase{"tangential", "cameras.txt", 4, "7 OPENCV 640 480 500 500 320 240 0 0 0.01 0", "4", "tangential"},
        TextCase{"zero_width", "cameras.txt", 5, "2 PINHOLE 0 600 1 2 3 4", "5", "WIDTH"},
        TextCase{"duplicate_camera", "cameras.txt", 5, "7 PINHOLE 800 600 1 2 3 4", "5", "unique camera ids"},
        TextCase{"duplicate_name", "images.txt", 9, "9 1 0 0 0 0 0 0 2 images/a.jpg", "9",
                 "unique image names (image 9), found \"images/a.jpg\" again (image 5)"},
        TextCase{"quaternion_text", "images.txt", 5, "5 1 0 zero 0 0 0 0 7 images/a.jpg", "5", "the quaternion"},
        TextCase{"not_unit", "images.txt", 5, "5 1 1 0 0 0 0 0 7 images/a.jpg", "5", "unit quaternion"},
        TextCase{"missing_camera", "images.txt", 5, "5 1 0 0 0 0 0 0 3 images/a.jpg", "5", "CAMERA_ID defined"},
        TextCase{"points2d_not_triples", "images.txt", 6, "1 2 11 3 4", "6", "triples"},
        TextCase{"points2d_bad_id", "images.txt", 6, "10.5 20.25 -2 30 40 -1 50.75 60.5 3", "6", "POINT3D_ID"},
        TextCase{"points2d_unknown_point", "images.txt", 6, "10.5 20.25 12 30 40 -1 50.75 60.5 3", "5",
                 "POINT3D_IDs defined"},
        TextCase{"points2d_nan", "images.txt", 6, "10.5 nan 11 30 40 -1 50.75 60.5 3", "6", "point2D X Y"},
        TextCase{"track_odd", "points3D.txt", 4, "11 0.5 -0.25 4 255 0 17 0.75 5 0 1", "4", "pairs"},
        TextCase{"track_unknown_image", "points3D.txt", 4, "11 0.5 -0.25 4 255 0 17 0.75 6 0 1 1", "4",
                 "IMAGE_IDs defined"},
        TextCase{"track_index_range", "points3D.txt", 4, "11 0.5 -0.25 4 255 0 17 0.75 5 3 1 1", "4",
                 "POINT2D_IDX below 3"},
        TextCase{"track_disagrees", "points3D.txt", 4, "11 0.5 -0.25 4 255 0 17 0.75 5 1 1 1", "4", "to name this"},
        TextCase{"colour", "points3D.txt", 4, "11 0.5 -0.25 4 256 0 17 0.75 5 0 1 1", "4", "colour"},
        TextCase{"error_inf", "points3D.txt", 4, "11 0.5 -0.25 4 255 0 17 inf 5 0 1 1", "4", "ERROR"},
        TextCase{"name_outside", "images.txt", 5, "5 1 0 0 0 0 0 0 7 ../../../../etc/passwd", "5",
                 "an image name inside the dataset's folder"},
        TextCase{"name_absolute", "images.txt", 5, "5 1 0 0 0 0 0 0 7 /etc/passwd", "5", "an absolute path"}),
    [](const ::testing::TestParamInfo<TextCase>& info) { return std::string(info.param.label); });

// A binary model's image name that leaves the dataset's folder is refused at its record; allowed, it is read.
TEST(ColmapBinaryBadFile, ANameOutsideTheDatasetIsRefusedUnlessAllowed) {
  io::ColmapModel m = test::small_colmap_model();
  m.images.front().name = "../../outside.jpg";
  TempDir dir;
  test::write_colmap_binary(m, dir.path());
  const FormatError e = expect_format_error([&] { io::read_colmap_binary(dir.path()); });
  EXPECT_NE(e.location().find("image 1 of 3"), std::string::npos) << e.what();
  EXPECT_EQ(e.expected(), io::kNameInsideDataset);
  io::allow_names_outside_dataset(true);
  EXPECT_EQ(io::read_colmap_binary(dir.path()).images.front().name, "../../outside.jpg");
  io::allow_names_outside_dataset(false);
}

TEST(ColmapTextBadFile, MissingPointsLineAndMissingFiles) {
  TempDir dir;
  test::write_colmap_text(test::small_colmap_model(), dir.path());
  // Cut images.txt after the last image's pose line: its POINTS2D line is missing.
  std::string images = slurp(dir.file("images.txt"));
  images.resize(images.size() - 1);  // drop the final (empty) points line's newline
  std::ofstream(dir.file("images.txt"), std::ios::binary) << images;
  const auto e = expect_format_error([&] { io::read_colmap_text(dir.path()); });
  EXPECT_EQ(e.location(), "9");
  EXPECT_NE(what_of(e).find("POINTS2D line of image 9"), std::string::npos) << what_of(e);

  std::filesystem::remove(dir.file("points3D.txt"));
  const auto missing = expect_format_error([&] { io::read_colmap_text(dir.path()); });
  EXPECT_NE(what_of(missing).find("images.txt"), std::string::npos) << what_of(missing);  // still the cut file
  test::write_colmap_text(test::small_colmap_model(), dir.path());
  std::filesystem::remove(dir.file("points3D.txt"));
  const auto missing_points = expect_format_error([&] { io::read_colmap_text(dir.path()); });
  EXPECT_NE(what_of(missing_points).find("points3D.txt: expected a readable file"), std::string::npos)
      << what_of(missing_points);
  const auto empty_dir = expect_format_error([&] { io::read_colmap(dir.file("nothing")); });
  EXPECT_NE(what_of(empty_dir).find("cameras.bin or cameras.txt"), std::string::npos);
}

// Binary: every proper prefix of every file is a FormatError naming that file (never a crash or a read past
// the end), and so is a file with bytes to spare.
TEST(ColmapBinaryBadFile, EveryTruncationIsReported) {
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    TempDir dir;
    test::write_colmap_binary(test::small_colmap_model(), dir.path());
    const std::string full = slurp(dir.file(name));
    for (std::size_t len = 0; len < full.size(); ++len) {
      dir.write(name, full.substr(0, len));
      const auto e = expect_format_error([&] { io::read_colmap_binary(dir.path()); });
      ASSERT_EQ(e.file(), dir.file(name)) << name << " cut to " << len << ": " << what_of(e);
      ASSERT_FALSE(e.location().empty()) << what_of(e);
    }
    dir.write(name, full + std::string(3, '\0'));
    const auto extra = expect_format_error([&] { io::read_colmap_binary(dir.path()); });
    EXPECT_NE(what_of(extra).find("3 more bytes"), std::string::npos) << what_of(extra);
  }
}

// Overwrite bytes at `offset` of a binary file.
void patch(const TempDir& dir, const char* name, std::size_t offset, const std::string& bytes) {
  std::string s = slurp(dir.file(name));
  s.replace(offset, bytes.size(), bytes);
  dir.write(name, s);
}

std::string le(uint64_t v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

struct BinCase {
  const char* label;
  const char* file;
  std::size_t offset;
  std::string bytes;
  std::string location_fragment;
  std::string fragment;
};
void PrintTo(const BinCase& c, std::ostream* os) { *os << c.label; }

class ColmapBinaryBadValue : public ::testing::TestWithParam<BinCase> {};

TEST_P(ColmapBinaryBadValue, RaisesFormatErrorNamingRecord) {
  const BinCase& c = GetParam();
  TempDir dir;
  test::write_colmap_binary(test::small_colmap_model(), dir.path());
  patch(dir, c.file, c.offset, c.bytes);
  const auto e = expect_format_error([&] { io::read_colmap(dir.path()); });
  EXPECT_EQ(e.file(), dir.file(c.file)) << what_of(e);
  EXPECT_NE(e.location().find(c.location_fragment), std::string::npos) << what_of(e);
  EXPECT_NE(what_of(e).find(c.fragment), std::string::npos) << what_of(e);
}

constexpr uint64_t kNaN = 0x7ff8000000000000ull;
// Offsets in small_colmap_model's files: cameras.bin: count 0, camera 1 at 8 (id 8, model 12, params from 32),
// camera 2 at 72. images.bin: image 1 at 8 (id 8, qw 12, tx 44, camera_id 68, name 72 "images/a.jpg\0",
// points2D count 85, first x 93). points3D.bin: point 1 at 8 (id 8, x 16, rgb 40, error 43, track length 51).
INSTANTIATE_TEST_SUITE_P(
    Cases, ColmapBinaryBadValue,
    ::testing::Values(
        BinCase{"huge_camera_count", "cameras.bin", 0, le(1ull << 40, 8), "byte 8", "cameras (at least"},
        BinCase{"unknown_model_id", "cameras.bin", 12, le(42, 4), "camera 1 of 2", "camera model id"},
        BinCase{"nan_param", "cameras.bin", 32, le(kNaN, 8), "camera 1 of 2 (byte 32)", "NaN"},
        BinCase{"huge_image_count", "images.bin", 0, le(~0ull, 8), "byte 8", "images (at least"},
        BinCase{"nan_quaternion", "images.bin", 12, le(kNaN, 8), "image 1 of 3", "the quaternion qvec"},
        BinCase{"zero_quaternion", "images.bin", 12, le(0, 8) + le(0, 8) + le(0, 8) + le(0, 8), "image 1 of 3",
                "unit quaternion"},
        BinCase{"unknown_camera", "images.bin", 68, le(3, 4), "image 1 of 3", "CAMERA_ID defined"},
        BinCase{"huge_points2d", "images.bin", 85, le(1ull << 50, 8), "image 1 of 3", "points2D"},
        BinCase{"bad_point3d_id", "images.bin", 93 + 16, le(static_cast<uint64_t>(-5), 8), "image 1 of 3",
                "-1 or more"},
        BinCase{"nan_point", "points3D.bin", 16, le(kNaN, 8), "point 1 of 3", "the position"},
        BinCase{"huge_track", "points3D.bin", 51, le(1ull << 60, 8), "point 1 of 3", "track elements"},
        BinCase{"track_unknown_image", "points3D.bin", 59, le(77, 4), "point 1 of 3", "IMAGE_IDs defined"},
        BinCase{"track_index_range", "points3D.bin", 63, le(9, 4), "point 1 of 3", "POINT2D_IDX below"}),
    [](const ::testing::TestParamInfo<BinCase>& info) { return std::string(info.param.label); });

}  // namespace
}  // namespace sppnet::synth
