// NVM_V3 import against files written here in VisualSFM's published layout, and bad input of every kind.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/core/conventions.h"
#include "synth/io/nvm.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::expect_format_error;
using test::TempDir;

constexpr int kW = 1920, kH = 1080;
constexpr double kFocal = 1600;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

struct Scene {
  std::vector<std::string> names{"seq1/frame00001.jpg", "seq1/frame00002.jpg", "seq2/frame00001.jpg"};
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> points{{0.1, 0.2, 5}, {-0.4, 0.1, 6}, {0.3, -0.3, 4.5}, {0, 0, 7}};
  Scene() {
    for (int i = 0; i < 3; ++i) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(0.05 * (i + 1), Eigen::Vector3d(0.2, 1, 0.1).normalized()));
      poses.push_back(Pose::from_qc(q, Eigen::Vector3d(0.2 * i, -0.1 * i, 0.05 * i)));
    }
  }
  // NVM measurement (relative to the image centre) of point p in camera v.
  Eigen::Vector2d measurement(int v, int p) const {
    const Intrinsics K{kW, kH, kFocal, kFocal, kW / 2.0, kH / 2.0, 0, 0};
    return pixel_to_nvm_measurement(*project(K, poses[v], points[p]), Eigen::Vector2d(K.cx, K.cy));
  }
};

// One model as VisualSFM writes it: camera lines, then point lines; every point seen by every camera, feature
// index = point index (point 3 reuses feature 0 in camera 0, to check shared keypoints).
std::vector<std::string> model_lines(const Scene& s) {
  std::vector<std::string> l;
  l.push_back(std::to_string(s.names.size()));
  for (std::size_t i = 0; i < s.names.size(); ++i) {
    const Pose& p = s.poses[i];
    l.push_back(s.names[i] + " " + fmt(kFocal) + " " + fmt(p.q.w()) + " " + fmt(p.q.x()) + " " + fmt(p.q.y()) + " " +
                fmt(p.q.z()) + " " + fmt(p.c.x()) + " " + fmt(p.c.y()) + " " + fmt(p.c.z()) + " 0 0");
  }
  l.push_back(std::to_string(s.points.size()));
  for (std::size_t j = 0; j < s.points.size(); ++j) {
    const Eigen::Vector3d& X = s.points[j];
    std::string line = fmt(X.x()) + " " + fmt(X.y()) + " " + fmt(X.z()) + " 10 20 " + std::to_string(30 + j) + " 3";
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector2d m = s.measurement(v, static_cast<int>(j));
      const std::size_t feat = (j == 3 && v == 0) ? 0 : j;
      line += " " + std::to_string(v) + " " + std::to_string(feat) + " " + fmt(m.x()) + " " + fmt(m.y());
    }
    l.push_back(line);
  }
  return l;
}

std::vector<std::string> file_lines(const Scene& s) {
  std::vector<std::string> l{"NVM_V3", ""};
  for (const auto& x : model_lines(s)) l.push_back(x);
  l.push_back("");
  l.push_back("0");
  return l;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(Nvm, ReadsCamerasPointsAndMeasurements) {
  TempDir dir;
  const Scene s;
  const std::string path = dir.write("reconstruction.nvm", join(file_lines(s)));
  const Map m = io::read_nvm(path, io::same_size_for_all(kW, kH));
  ASSERT_EQ(m.views.size(), 3u);
  ASSERT_EQ(m.points.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    const View& v = m.views[i];
    EXPECT_EQ(v.name, s.names[i]);
    EXPECT_EQ(v.intrinsics, (Intrinsics{kW, kH, kFocal, kFocal, 960, 540, 0, 0}));
    EXPECT_LT(position_error(v.pose, s.poses[i]), 1e-12);
    EXPECT_LT(rotation_error_deg(v.pose, s.poses[i]), 1e-9);
    EXPECT_FALSE(v.train || v.test || v.synthetic);
  }
  EXPECT_EQ(m.views[0].keypoints.size(), 3u);  // feature 0 shared by points 0 and 3
  EXPECT_EQ(m.views[1].keypoints.size(), 4u);
  EXPECT_EQ(m.points[3].track[0], (Observation{0, 0}));
  EXPECT_EQ(m.points[1].rgb, (std::array<uint8_t, 3>{10, 20, 31}));
  // Every observation except the deliberately shared one reprojects onto its keypoint in our pixel convention.
  for (std::size_t j = 0; j < 3; ++j) {
    ASSERT_EQ(m.points[j].track.size(), 3u);
    EXPECT_TRUE(m.points[j].xyz.isApprox(s.points[j]));
    for (const Observation& o : m.points[j].track) {
      const View& v = m.views[o.view];
      const Keypoint& k = v.keypoints[o.keypoint];
      const Eigen::Vector2d px = *project(v.intrinsics, v.pose, m.points[j].xyz);
      EXPECT_NEAR(k.x, px.x(), 1e-9);
      EXPECT_NEAR(k.y, px.y(), 1e-9);
    }
  }
}

TEST(Nvm, ReadsAllModelsAndKeepsTheFirst) {
  TempDir dir;
  Scene a, b;
  b.names = {"x/a.jpg", "x/b.jpg", "x/c.jpg"};
  std::vector<std::string> l{"NVM_V3", ""};
  for (const auto& x : model_lines(a)) l.push_back(x);
  for (const auto& x : model_lines(b)) l.push_back(x);
  l.insert(l.end(), {"0", "", "1 0"});  // end of models, then VisualSFM's PLY note: ignored
  const std::string path = dir.write("two.nvm", join(l));
  const auto models = io::read_nvm_models(path, io::same_size_for_all(kW, kH));
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[1].views[0].name, "x/a.jpg");
  EXPECT_EQ(io::read_nvm(path, io::same_size_for_all(kW, kH)), models[0]);
}

TEST(Nvm, EndOfFileWithoutTerminatingZeroIsAccepted) {
  TempDir dir;
  auto l = file_lines(Scene());
  l.pop_back();
  EXPECT_EQ(io::read_nvm(dir.write("r.nvm", join(l)), io::same_size_for_all(kW, kH)).views.size(), 3u);
}

TEST(Nvm, FixedKGivesCalibrationAndMeasurementOrigin) {
  TempDir dir;
  auto l = file_lines(Scene());
  l[0] = "NVM_V3 FixedK 1500 950 1510 530 0";
  const Map m = io::read_nvm(dir.write("r.nvm", join(l)), io::same_size_for_all(kW, kH));
  EXPECT_EQ(m.views[0].intrinsics, (Intrinsics{kW, kH, 1500, 1510, 950, 530, 0, 0}));
  const Eigen::Vector2d meas = Scene().measurement(1, 0);
  const Keypoint& k = m.views[1].keypoints[0];
  EXPECT_NEAR(k.x, meas.x() + 950, 1e-9);
  EXPECT_NEAR(k.y, meas.y() + 530, 1e-9);
}

TEST(Nvm, RadialIsDimensionless) {
  // r acts on normalised coordinates: k1 = −r, k2 = 3r², whatever the focal length (not −r·f²).
  TempDir dir;
  auto l = file_lines(Scene());
  l[3].replace(l[3].size() - 3, 3, "-0.05 0");  // camera 0's "r 0"
  const Map m = io::read_nvm(dir.write("r.nvm", join(l)), io::same_size_for_all(kW, kH));
  EXPECT_EQ(m.views[0].intrinsics.k1, 0.05);
  EXPECT_DOUBLE_EQ(m.views[0].intrinsics.k2, 3 * 0.05 * 0.05);
  EXPECT_EQ(m.views[1].intrinsics.k1, 0.0);
}

// The scene's measurements written as absolute pixels from the corner (COLMAP's export) instead of centred.
std::vector<std::string> corner_lines(const Scene& s) {
  std::vector<std::string> l = file_lines(s);
  const Eigen::Vector2d centre(kW / 2.0, kH / 2.0);
  for (std::size_t j = 0; j < s.points.size(); ++j) {
    std::string& line = l[2 + 1 + s.names.size() + 1 + j];
    line = line.substr(0, line.find(" 3 ") + 2);
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector2d px = s.measurement(v, static_cast<int>(j)) + centre;
      line += " " + std::to_string(v) + " " + std::to_string((j == 3 && v == 0) ? 0 : j) + " " + fmt(px.x()) + " " +
              fmt(px.y());
    }
  }
  return l;
}

TEST(Nvm, NegativeMeasurementsMeanTheCentredConvention) {
  TempDir dir;
  io::NvmReading reading;
  const Map m = io::read_nvm(dir.write("r.nvm", join(file_lines(Scene()))), io::same_size_for_all(kW, kH),
                             io::NvmOrigin::detect, &reading);
  EXPECT_EQ(reading.origin, io::NvmOrigin::centre);
  EXPECT_EQ(reading.reason, "negative measurements");
  EXPECT_EQ(reading.measurements, 3u + 4u + 4u);
  EXPECT_LT(reading.median_reprojection_px, 1e-6);
}

// Corner pixels are never negative: a file with negative measurements cannot be read from the corner, whatever
// --nvm-origin says, and the refusal names the file and the reading that fits.
TEST(Nvm, NegativeMeasurementsCannotBeReadFromTheCorner) {
  TempDir dir;
  const std::string path = dir.write("r.nvm", join(file_lines(Scene())));
  const FormatError e = expect_format_error([&] { io::read_nvm(path, io::same_size_for_all(kW, kH), io::NvmOrigin::corner); });
  EXPECT_EQ(e.file(), path);
  EXPECT_NE(e.found().find("--nvm-origin centre"), std::string::npos) << e.what();
}

TEST(Nvm, AbsolutePixelsAreDetectedByReprojection) {
  TempDir dir;
  const std::string path = dir.write("corner.nvm", join(corner_lines(Scene())));
  io::NvmReading reading;
  const Map m = io::read_nvm(path, io::same_size_for_all(kW, kH), io::NvmOrigin::detect, &reading);
  EXPECT_EQ(reading.origin, io::NvmOrigin::corner);
  EXPECT_EQ(reading.reason.rfind("reprojection: ", 0), 0u) << reading.reason;
  EXPECT_LT(reading.median_reprojection_px, 1e-6);
  // Same keypoints as the centred file gives.
  const Map centred = io::read_nvm(dir.write("centred.nvm", join(file_lines(Scene()))), io::same_size_for_all(kW, kH));
  for (std::size_t v = 0; v < 3; ++v)
    for (std::size_t k = 0; k < m.views[v].keypoints.size(); ++k) {
      EXPECT_NEAR(m.views[v].keypoints[k].x, centred.views[v].keypoints[k].x, 1e-9);
      EXPECT_NEAR(m.views[v].keypoints[k].y, centred.views[v].keypoints[k].y, 1e-9);
    }
  // Read as centred on purpose, the same file reprojects half an image off, and says it was told so.
  io::NvmReading forced;
  io::read_nvm(path, io::same_size_for_all(kW, kH), io::NvmOrigin::centre, &forced);
  EXPECT_EQ(forced.origin, io::NvmOrigin::centre);
  EXPECT_EQ(forced.reason, "given");
  EXPECT_GT(forced.median_reprojection_px, 500);
}

TEST(Nvm, CentredMeasurementsWithoutNegativesAreDetectedByReprojection) {
  // Every point in the lower right quarter of every image: centred measurements, none negative.
  Scene s;
  s.points = {{0.3, 0.2, 5}, {0.5, 0.25, 6}, {0.4, 0.3, 4.5}, {0.6, 0.35, 7}};
  for (int v = 0; v < 3; ++v)
    for (int p = 0; p < 4; ++p) ASSERT_GT(s.measurement(v, p).minCoeff(), 0);
  TempDir dir;
  io::NvmReading reading;
  io::read_nvm(dir.write("r.nvm", join(file_lines(s))), io::same_size_for_all(kW, kH), io::NvmOrigin::detect, &reading);
  EXPECT_EQ(reading.origin, io::NvmOrigin::centre);
  EXPECT_EQ(reading.reason.rfind("reprojection: ", 0), 0u) << reading.reason;
  EXPECT_LT(reading.median_reprojection_px, 1e-6);
}

TEST(Nvm, OriginNames) {
  EXPECT_EQ(io::parse_nvm_origin("centre"), io::NvmOrigin::centre);
  EXPECT_EQ(io::parse_nvm_origin("center"), io::NvmOrigin::centre);
  EXPECT_EQ(io::parse_nvm_origin("corner"), io::NvmOrigin::corner);
  EXPECT_EQ(io::parse_nvm_origin("detect"), io::NvmOrigin::detect);
  EXPECT_THROW(io::parse_nvm_origin("middle"), std::invalid_argument);
  EXPECT_STREQ(io::nvm_origin_name(io::NvmOrigin::corner), "corner");
}

TEST(Nvm, SizesByNameMissingImageIsAnError) {
  TempDir dir;
  const std::string path = dir.write("reconstruction.nvm", join(file_lines(Scene())));
  const auto e = expect_format_error([&] {
    io::read_nvm(path, io::sizes_by_name({{"seq1/frame00001.jpg", {kW, kH}}, {"seq1/frame00002.jpg", {kW, kH}}}));
  });
  EXPECT_EQ(e.location(), "6");
  EXPECT_NE(std::string(e.what()).find("seq2/frame00001.jpg"), std::string::npos) << e.what();
}

// Each case: the line to corrupt (0-based in file_lines), its new text (or drop the rest of the file), the line
// the error must name, and a fragment of the message.
struct BadCase {
  const char* label;
  int line;
  std::string text;
  bool truncate_after;
  std::string expect_location;
  std::string expect_fragment;
};

// Keeps CTest's test list readable (gtest would dump the bytes of the struct).
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label; }

class NvmBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(NvmBad, RaisesFormatErrorNamingFileAndLine) {
  const BadCase& c = GetParam();
  auto l = file_lines(Scene());
  if (c.line >= 0) l[c.line] = c.text;
  if (c.truncate_after) l.resize(c.line + 1);
  TempDir dir;
  const std::string path = dir.write("reconstruction.nvm", join(l));
  const auto e = expect_format_error([&] { io::read_nvm(path, io::same_size_for_all(kW, kH)); });
  const std::string what = e.what();
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.location(), c.expect_location) << what;
  EXPECT_NE(what.find("reconstruction.nvm"), std::string::npos) << what;
  EXPECT_NE(what.find(c.expect_fragment), std::string::npos) << what;
}

const Scene kScene;
const std::string kCam0 = model_lines(kScene)[1];
std::string with_token(const std::string& line, int index, const std::string& token) {
  std::vector<std::string> t;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t j = line.find(' ', i);
    t.push_back(line.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  t[static_cast<std::size_t>(index)] = token;
  std::string out;
  for (std::size_t k = 0; k < t.size(); ++k) out += (k ? " " : "") + t[k];
  return out;
}
const std::string kPoint0 = model_lines(kScene)[5];

INSTANTIATE_TEST_SUITE_P(
    Cases, NvmBad,
    ::testing::Values(
        BadCase{"header", 0, "NVM_V2", false, "1", "expected the header NVM_V3"},
        BadCase{"r9t", 0, "NVM_V3_R9T", false, "1", "not supported"},
        BadCase{"centre", 3, with_token(kCam0, 7, "abc"), false, "4", "expected 3 numbers for the camera centre"},
        BadCase{"nan_focal", 3, with_token(kCam0, 1, "nan"), false, "4", "a number for the focal length"},
        BadCase{"inf_quat", 3, with_token(kCam0, 3, "inf"), false, "4", "the quaternion"},
        BadCase{"zero_quat", 3, with_token(with_token(kCam0, 2, "0"), 3, "0"), false, "4", "unit quaternion"},
        BadCase{"negative_focal", 3, with_token(kCam0, 1, "-5"), false, "4", "positive focal length"},
        BadCase{"no_final_zero", 3, kCam0.substr(0, kCam0.size() - 2), false, "4", "the 0 that ends"},
        BadCase{"trailing", 3, kCam0 + " 7", false, "4", "end of line after the camera"},
        BadCase{"camera_count_text", 2, "three", false, "3", "the number of cameras"},
        BadCase{"camera_count_negative", 2, "-3", false, "3", "the number of cameras"},
        BadCase{"too_many_cameras", 2, "4", false, "7", "a number for the focal length"},
        BadCase{"truncated_cameras", 4, kCam0, true, "6", "camera 3 of 3"},
        BadCase{"truncated_points", 9, kPoint0, true, "11", "point 4 of 4"},
        BadCase{"wrong_nmeas", 7, with_token(kPoint0, 6, "2"), false, "8", "2 measurements"},
        BadCase{"camera_index", 7, with_token(kPoint0, 7, "3"), false, "8", "a camera index"},
        BadCase{"negative_feature", 7, with_token(kPoint0, 8, "-1"), false, "8", "a feature index"},
        BadCase{"colour", 7, with_token(kPoint0, 3, "256"), false, "8", "a colour channel"},
        BadCase{"nan_point", 7, with_token(kPoint0, 0, "NaN"), false, "8", "the point position"},
        BadCase{"nan_measurement", 7, with_token(kPoint0, 9, "nan"), false, "8", "the measurement"},
        BadCase{"point_count", 6, "1e3", false, "7", "the number of points"},
        BadCase{"name_outside", 3, with_token(kCam0, 0, "../../../../etc/passwd"), false, "4",
                "an image name inside the dataset's folder (or --allow-outside-names), found \"../../../../etc/passwd\", "
                "a '..' component"},
        BadCase{"name_absolute", 3, with_token(kCam0, 0, "/etc/passwd"), false, "4", "an absolute path"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.label); });

TEST(NvmBadFile, MissingAndEmptyFiles) {
  TempDir dir;
  const auto missing = expect_format_error([&] { io::read_nvm(dir.file("nope.nvm"), io::same_size_for_all(kW, kH)); });
  EXPECT_NE(std::string(missing.what()).find("nope.nvm"), std::string::npos);
  const std::string empty = dir.write("empty.nvm", "");
  const auto e = expect_format_error([&] { io::read_nvm(empty, io::same_size_for_all(kW, kH)); });
  EXPECT_EQ(e.location(), "1");
  const std::string no_model = dir.write("none.nvm", "NVM_V3\n\n0\n");
  const auto n = expect_format_error([&] { io::read_nvm(no_model, io::same_size_for_all(kW, kH)); });
  EXPECT_NE(std::string(n.what()).find("at least one model"), std::string::npos);
}

TEST(NvmBadFile, BinaryGarbageIsAnErrorNotACrash) {
  TempDir dir;
  std::string junk = "NVM_V3\n2\n";
  for (int i = 0; i < 300; ++i) junk += static_cast<char>((i * 37 + 11) % 256);
  const std::string path = dir.write("junk.nvm", junk);
  expect_format_error([&] { io::read_nvm(path, io::same_size_for_all(kW, kH)); });
}

}  // namespace
}  // namespace sppnet::synth
