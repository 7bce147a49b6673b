// Cambridge Landmarks pose lists: the published layout, matching against NVM names, and bad input.
#include <string>

#include <gtest/gtest.h>

#include "synth/core/conventions.h"
#include "synth/io/cambridge.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

const char* kHeader = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";

TEST(Cambridge, ReadsPublishedLayout) {
  TempDir dir;
  const std::string path = dir.write("dataset_train.txt",
                                     std::string(kHeader) +
                                         "seq1/frame00001.png 1.5 -2.25 3 0.5 0.5 0.5 0.5\n"
                                         "seq1/frame00002.png -0.5 0.125 0.25 0.70710678 0 0.70710678 0\n");
  const auto list = io::read_cambridge_list(path);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].name, "seq1/frame00001.png");
  EXPECT_EQ(list[0].line, 4u);
  // XYZ is the centre and WPQR the world→camera quaternion, stored as is.
  EXPECT_EQ(list[0].pose.c, Eigen::Vector3d(1.5, -2.25, 3));
  EXPECT_NEAR(list[0].pose.q.w(), 0.5, 1e-15);
  EXPECT_NEAR(list[1].pose.q.y(), 1 / std::sqrt(2.0), 1e-8);
  EXPECT_NEAR(list[1].pose.q.norm(), 1.0, 1e-15);
}

TEST(Cambridge, NameWithoutExtension) {
  EXPECT_EQ(io::name_without_extension("seq1/frame00001.jpg"), "seq1/frame00001");
  EXPECT_EQ(io::name_without_extension("seq1.d/frame"), "seq1.d/frame");
  EXPECT_EQ(io::name_without_extension("a.b.png"), "a.b");
}

Map three_views() {
  Map m;
  for (const char* n : {"seq1/frame00001.jpg", "seq1/frame00002.jpg", "seq2/frame00001.jpg"}) {
    View v;
    v.name = n;
    v.pose = Pose::from_qc(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), Eigen::Vector3d(1, 2, 3));
    m.views.push_back(v);
  }
  return m;
}

TEST(Cambridge, SplitMatchesIgnoringExtension) {
  Map m = three_views();
  const Pose same = m.views[0].pose;
  const std::vector<io::PoseEntry> train{{"seq1/frame00001.png", same, 4}, {"seq1/frame00002.png", same, 5}};
  Pose moved = same;
  moved.c.x() += 0.5;
  const std::vector<io::PoseEntry> test{{"seq2/frame00001.png", moved, 4}, {"seq3/frame00009.png", same, 5}};
  const auto r = io::apply_cambridge_split(m, train, test);
  EXPECT_EQ(r.train, 2u);
  EXPECT_EQ(r.test, 1u);
  EXPECT_TRUE(m.views[0].train && m.views[1].train && !m.views[2].train);
  EXPECT_TRUE(m.views[2].test && !m.views[0].test);
  EXPECT_TRUE(r.missing_train.empty());
  ASSERT_EQ(r.missing_test.size(), 1u);
  EXPECT_EQ(r.missing_test[0], "seq3/frame00009.png");
  EXPECT_DOUBLE_EQ(r.max_position_gap, 0.5);
  EXPECT_NEAR(r.max_rotation_gap_deg, 0.0, 1e-6);
}

TEST(Cambridge, ImageInBothListsIsAnError) {
  Map m = three_views();
  const Pose p = m.views[0].pose;
  const auto e = expect_format_error([&] {
    io::apply_cambridge_split(m, {{"seq1/frame00001.png", p, 4}}, {{"seq1/frame00001.png", p, 7}}, "dataset_test.txt");
  });
  EXPECT_EQ(e.file(), "dataset_test.txt");
  EXPECT_EQ(e.location(), "7");
}

struct BadList {
  const char* label;
  std::string body;  // after the header
  std::string location;
  std::string fragment;
};
void PrintTo(const BadList& c, std::ostream* os) { *os << c.label; }

class CambridgeBad : public ::testing::TestWithParam<BadList> {};

TEST_P(CambridgeBad, RaisesFormatErrorNamingFileAndLine) {
  TempDir dir;
  const std::string path = dir.write("dataset_test.txt", std::string(kHeader) + GetParam().body);
  const auto e = expect_format_error([&] { io::read_cambridge_list(path); });
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.location(), GetParam().location) << e.what();
  EXPECT_NE(std::string(e.what()).find("dataset_test.txt:" + GetParam().location + ": expected"), std::string::npos)
      << e.what();
  EXPECT_NE(std::string(e.what()).find(GetParam().fragment), std::string::npos) << e.what();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CambridgeBad,
    ::testing::Values(
        BadList{"text_in_position", "a.png 1 2 3 1 0 0 0\nb.png 1 x 3 1 0 0 0\n", "5",
                "3 numbers for the camera position (X Y Z), found \"1 x 3\""},
        BadList{"nan", "a.png 1 2 nan 1 0 0 0\n", "4", "camera position"},
        BadList{"short_quaternion", "a.png 1 2 3 1 0 0\n", "4", "4 numbers for the quaternion"},
        BadList{"extra_column", "a.png 1 2 3 1 0 0 0 9\n", "4", "end of line"},
        BadList{"not_unit", "a.png 1 2 3 2 0 0 0\n", "4", "unit quaternion"},
        BadList{"duplicate", "a.png 1 2 3 1 0 0 0\na.jpg 1 2 3 1 0 0 0\n", "5", "first on line 4"},
        BadList{"name_only", "a.png\n", "4", "camera position"},
        BadList{"name_outside", "a.png 1 2 3 1 0 0 0\n../scene0/images/test/frame-00003.png 1 2 3 1 0 0 0\n", "5",
                "an image name inside the dataset's folder (or --allow-outside-names), found "
                "\"../scene0/images/test/frame-00003.png\", a '..' component"},
        BadList{"name_absolute", "/etc/passwd 1 2 3 1 0 0 0\n", "4", "an absolute path"}),
    [](const ::testing::TestParamInfo<BadList>& info) { return std::string(info.param.label); });

TEST(CambridgeBadFile, MissingFileAndShortHeader) {
  TempDir dir;
  const auto missing = expect_format_error([&] { io::read_cambridge_list(dir.file("dataset_train.txt")); });
  EXPECT_NE(std::string(missing.what()).find("dataset_train.txt"), std::string::npos);
  const std::string short_header = dir.write("dataset_train.txt", "Visual Landmark Dataset V1\n");
  const auto e = expect_format_error([&] { io::read_cambridge_list(short_header); });
  EXPECT_EQ(e.location(), "2");
  EXPECT_NE(std::string(e.what()).find("3 header lines"), std::string::npos);
}

TEST(CambridgeBadFile, HeaderOnlyIsAnEmptyList) {
  TempDir dir;
  EXPECT_TRUE(io::read_cambridge_list(dir.write("dataset_train.txt", kHeader)).empty());
}

}  // namespace
}  // namespace sppnet::synth
