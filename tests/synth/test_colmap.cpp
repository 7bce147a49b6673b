// COLMAP import: the same model written as TEXT and as BINARY must import identically, with our conventions.
#include <filesystem>

#include <gtest/gtest.h>

#include "tests/support/colmap_writer.h"
#include "synth/core/conventions.h"
#include "synth/io/colmap_model.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

struct Written {
  TempDir dir;
  std::string text, binary;
  explicit Written(const io::ColmapModel& m) {
    text = dir.file("text");
    binary = dir.file("binary");
    std::filesystem::create_directories(text);
    std::filesystem::create_directories(binary);
    test::write_colmap_text(m, text);
    test::write_colmap_binary(m, binary);
  }
};

TEST(Colmap, TextAndBinaryAgreeExactly) {
  const Written w(test::small_colmap_model());
  const io::ColmapModel t = io::read_colmap_text(w.text);
  const io::ColmapModel b = io::read_colmap_binary(w.binary);
  ASSERT_EQ(t.images.size(), 3u);
  ASSERT_EQ(b.images.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(t.images[i].q.coeffs(), b.images[i].q.coeffs());
    EXPECT_EQ(t.images[i].t, b.images[i].t);
    EXPECT_EQ(t.images[i].name, b.images[i].name);
  }
  const Map mt = io::colmap_to_map(t), mb = io::colmap_to_map(b);
  EXPECT_TRUE(mt == mb);
  // read_colmap picks the layout by what the folder holds.
  EXPECT_TRUE(io::read_colmap(w.text) == mt);
  EXPECT_TRUE(io::read_colmap(w.binary) == mb);
}

TEST(Colmap, ConvertsToOurConventions) {
  const io::ColmapModel src = test::small_colmap_model();
  const Written w(src);
  const Map m = io::read_colmap(w.binary);
  // Views in image-id order: 1 (b), 5 (a), 9 (c); points in id order: 3, 11, 40.
  ASSERT_EQ(m.views.size(), 3u);
  EXPECT_EQ(m.views[0].name, "images/b.jpg");
  EXPECT_EQ(m.views[1].name, "images/a.jpg");
  EXPECT_TRUE(m.views[2].keypoints.empty());
  // COLMAP's t is −R·c.
  const io::ColmapImage& a = src.images[0];
  const View& va = m.views[1];
  EXPECT_TRUE(va.pose.translation().isApprox(a.t, 1e-14));
  EXPECT_TRUE(va.pose.c.isApprox(-(a.q.toRotationMatrix().transpose() * a.t), 1e-14));
  EXPECT_EQ(va.intrinsics, (Intrinsics{640, 480, 512.25, 512.25, 320.5, 239.75, -0.0125, 0.003}));
  EXPECT_EQ(m.views[0].intrinsics, (Intrinsics{800, 600, 600.5, 601.25, 400.125, 299.875, 0, 0}));
  // Keypoints are points2D as written (COLMAP's pixel convention is ours); tracks keep point2D indices.
  EXPECT_EQ(va.keypoints[2].x, 50.75);
  EXPECT_EQ(va.keypoints[2].y, 60.5);
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.points[0].xyz, Eigen::Vector3d(-1.5, 0.125, 6.5));
  EXPECT_EQ(m.points[0].rgb, (std::array<uint8_t, 3>{1, 2, 3}));
  ASSERT_EQ(m.points[0].track.size(), 2u);
  EXPECT_EQ(m.points[0].track[0], (Observation{0, 0}));
  EXPECT_EQ(m.points[0].track[1], (Observation{1, 2}));
}

TEST(Colmap, SupportedCameraModels) {
  auto K = [](const std::string& model, std::vector<double> params) {
    return io::colmap_intrinsics(io::ColmapCamera{1, model, 100, 50, std::move(params), "3"}, "cameras.txt");
  };
  EXPECT_EQ(K("SIMPLE_PINHOLE", {90, 50, 25}), (Intrinsics{100, 50, 90, 90, 50, 25, 0, 0}));
  EXPECT_EQ(K("SIMPLE_RADIAL", {90, 50, 25, 0.1}), (Intrinsics{100, 50, 90, 90, 50, 25, 0.1, 0}));
  EXPECT_EQ(K("OPENCV", {90, 91, 50, 25, 0.1, -0.02, 0, 0}), (Intrinsics{100, 50, 90, 91, 50, 25, 0.1, -0.02}));
}

TEST(Colmap, UnsupportedCameraModelsAreReported) {
  auto K = [](const std::string& model, std::vector<double> params) {
    return io::colmap_intrinsics(io::ColmapCamera{4, model, 100, 50, std::move(params), "3"}, "cameras.txt");
  };
  const auto tangential = expect_format_error([&] { K("OPENCV", {90, 91, 50, 25, 0.1, -0.02, 0.001, 0}); });
  EXPECT_EQ(tangential.location(), "3");
  EXPECT_NE(std::string(tangential.what()).find("tangential"), std::string::npos) << tangential.what();
  const auto fisheye = expect_format_error([&] { K("OPENCV_FISHEYE", {90, 91, 50, 25, 0, 0, 0, 0}); });
  EXPECT_NE(std::string(fisheye.what()).find("a supported camera model"), std::string::npos);
  EXPECT_NE(std::string(fisheye.what()).find("camera 4"), std::string::npos);
  const auto count = expect_format_error([&] { K("PINHOLE", {90, 50, 25}); });
  EXPECT_NE(std::string(count.what()).find("4 parameters of PINHOLE"), std::string::npos);
  const auto focal = expect_format_error([&] { K("PINHOLE", {0, 50, 25, 1}); });
  EXPECT_NE(std::string(focal.what()).find("positive focal"), std::string::npos);
}

TEST(Colmap, ModelNamesAndIds) {
  EXPECT_EQ(io::colmap_model_name(0), "SIMPLE_PINHOLE");
  EXPECT_EQ(io::colmap_model_name(4), "OPENCV");
  EXPECT_EQ(io::colmap_model_name(11), "");
  EXPECT_EQ(io::colmap_model_name(-1), "");
  EXPECT_EQ(io::colmap_param_count("RADIAL"), 5);
  EXPECT_EQ(io::colmap_param_count("NOPE"), -1);
}

}  // namespace
}  // namespace sppnet::synth
