// `sppnet import colmap` on a model made by COLMAP itself (the Debian package, run headless on the CPU): a
// textured scene of a few planes is rendered from known cameras, COLMAP extracts, matches and maps it, and both
// its binary model and its text model are imported with its database (the same map, number for number), and the
// text model once more without it (SIFT run by the import).
// Skipped when `colmap` is not on PATH; CI installs it through scripts/install-deps.sh.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/temp_dir.h"
#include "run_sppnet.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 640, kHeight = 480, kViews = 10;
constexpr double kFocal = 500;

bool colmap_on_path() { return std::system("command -v colmap >/dev/null 2>&1") == 0; }

// Blurred noise at two scales under random discs and rectangles: texture SIFT finds everywhere.
cv::Mat make_texture(int width, int height, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(height / 16, width / 16, CV_8UC3), fine(height, width, CV_8UC3);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, coarse, {width, height}, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, {0, 0}, 1.5);
  cv::Mat tex;
  cv::addWeighted(coarse, 0.6, fine, 0.4, 0, tex);
  for (int i = 0; i < width * height / 4000; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    const cv::Point c(rng.uniform(0, width), rng.uniform(0, height));
    const int r = rng.uniform(4, 30);
    if (rng.uniform(0, 2)) {
      cv::circle(tex, c, r, colour, cv::FILLED, cv::LINE_AA);
    } else {
      cv::rectangle(tex, c, c + cv::Point(r, rng.uniform(4, 30)), colour, cv::FILLED, cv::LINE_AA);
    }
  }
  return tex;
}

// A textured rectangle in the world: texture pixel (u, v) lies at origin + u·du + v·dv (metres).
struct Plane {
  Eigen::Vector3d origin, du, dv;
  cv::Mat texture;
};

Plane plane(const Eigen::Vector3d& corner, const Eigen::Vector3d& right, const Eigen::Vector3d& down, int tex_width,
            int tex_height, uint64_t seed) {
  return {corner, right / tex_width, down / tex_height, make_texture(tex_width, tex_height, seed)};
}

// Back to front: a wall, a floor in front of it and two panels floating at different depths (camera frame of
// view 0: x right, y down, z forward). Every plane stays in front of every camera.
std::vector<Plane> make_scene() {
  std::vector<Plane> s;
  s.push_back(plane({-9, -5, 10}, {18, 0, 0}, {0, 6.5, 0}, 1440, 520, 1));                // wall
  s.push_back(plane({-9, 1.5, 10}, {18, 0, 0}, {0, 0, -7}, 1440, 560, 2));                // floor, z 10 → 3
  s.push_back(plane({-3.2, -2.0, 6.5}, {2.6, 0, 0.6}, {0, 3.0, 0}, 520, 600, 3));        // panel
  s.push_back(plane({0.8, -1.4, 4.5}, {1.6, 0, -0.4}, {0, 2.4, 0}, 400, 600, 4));        // nearer panel
  return s;
}

// World→camera of view i: moving sideways (and a little up and down) while turning toward the scene's middle.
Eigen::Isometry3d camera_from_world(int i) {
  const double s = double(i) / (kViews - 1) - 0.5;  // −0.5 … 0.5
  const Eigen::Vector3d centre(2.4 * s, 0.15 * std::sin(6.0 * s), 0.3 * s * s);
  const Eigen::Vector3d target(0, 0, 7);
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;  // rows: the camera axes in world coordinates
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = -r * centre;
  return t;
}

cv::Mat render(const std::vector<Plane>& scene, int view, uint64_t seed) {
  Eigen::Matrix3d k;
  k << kFocal, 0, kWidth / 2.0, 0, kFocal, kHeight / 2.0, 0, 0, 1;
  const Eigen::Isometry3d cw = camera_from_world(view);
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 110, 130));
  for (const Plane& p : scene) {
    Eigen::Matrix3d m;
    m.col(0) = cw.linear() * p.du;
    m.col(1) = cw.linear() * p.dv;
    m.col(2) = cw * p.origin;
    const Eigen::Matrix3d h = k * m;
    cv::Mat hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) hcv.at<double>(r, c) = h(r, c);
    }
    cv::Mat warped, mask;
    cv::warpPerspective(p.texture, warped, hcv, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::warpPerspective(cv::Mat(p.texture.size(), CV_8U, cv::Scalar(255)), mask, hcv, image.size(), cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT);
    warped.copyTo(image, mask);
  }
  cv::Mat noise(image.size(), CV_16SC3);
  cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0, 2);
  cv::Mat out;
  image.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(image, CV_8UC3);
  return image;
}

// The number after `label: ` on a line of the output, −1 when absent.
long count_of(const std::string& output, const std::string& label) {
  std::smatch m;
  if (!std::regex_search(output, m, std::regex("(^|\n)" + label + ": ([0-9]+)\n"))) return -1;
  return std::stol(m[2]);
}

class CliColmapRealData : public ::testing::Test {
 protected:
  TempDir dir;
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }

  // One COLMAP command, its output in a log file that is printed when it fails.
  void colmap(const std::string& args) {
    const std::string log = dir.file("colmap.log");
    const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap " + args + " >'" + log + "' 2>&1";
    const int status = std::system(cmd.c_str());
    if (status != 0) {
      std::ifstream in(log);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      FAIL() << "colmap " << args << " failed (" << status << "):\n" << text.substr(text.size() > 6000 ? text.size() - 6000 : 0);
    }
  }
};

TEST_F(CliColmapRealData, ImportsBinaryWithDatabaseAndText) {
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not on PATH: apt-get install colmap (scripts/install-deps.sh does)";

  const std::vector<Plane> scene = make_scene();
  fs::create_directories(dir.file("images"));
  for (int i = 0; i < kViews; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%03d.png", i);
    ASSERT_TRUE(cv::imwrite(dir.file("images/" + std::string(name)), render(scene, i, 100 + i)));
  }

  ASSERT_NO_FATAL_FAILURE(colmap("feature_extractor --database_path " + q("database.db") + " --image_path " +
                                 q("images") +
                                 " --ImageReader.single_camera 1 --ImageReader.camera_model PINHOLE"
                                 " --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2"
                                 " --SiftExtraction.max_num_features 2000"));
  ASSERT_NO_FATAL_FAILURE(colmap("exhaustive_matcher --database_path " + q("database.db") +
                                 " --SiftMatching.use_gpu 0 --SiftMatching.num_threads 2"));
  fs::create_directories(dir.file("sparse"));
  ASSERT_NO_FATAL_FAILURE(colmap("mapper --database_path " + q("database.db") + " --image_path " + q("images") +
                                 " --output_path " + q("sparse") + " --Mapper.num_threads 2"));
  ASSERT_TRUE(fs::exists(dir.file("sparse/0/cameras.bin"))) << "colmap mapper made no model";
  fs::create_directories(dir.file("text"));
  ASSERT_NO_FATAL_FAILURE(colmap("model_converter --input_path " + q("sparse/0") + " --output_path " + q("text") +
                                 " --output_type TXT"));

  // (a) The binary model with COLMAP's own keypoints and descriptors.
  const RunResult bin = sppnet("import colmap " + q("sparse/0") + " --images " + q("images") + " --database " +
                               q("database.db") + " -o " + q("ws_bin"));
  ASSERT_EQ(bin.status, 0) << bin.output;
  EXPECT_TRUE(has_line(bin.output, "observations matched to a keypoint: all (keypoints from the model's database)"))
      << bin.output;
  const long views = count_of(bin.output, "train views"), points = count_of(bin.output, "points");
  const long observations = count_of(bin.output, "observations");
  EXPECT_GE(views, kViews - 2) << bin.output;  // most images registered
  EXPECT_GT(points, 100) << bin.output;
  EXPECT_EQ(count_of(bin.output, "cameras"), 1) << bin.output;
  EXPECT_EQ(count_of(bin.output, "views with descriptors"), views) << bin.output;
  EXPECT_EQ(count_of(bin.output, "points removed \\(seen in fewer than 2 training views\\)"), 0) << bin.output;
  {  // scene.json says the keypoints are COLMAP's, so `localize` can tell that its own SIFT differs
    std::ifstream scene(dir.file("ws_bin/scene.json"));
    const std::string text((std::istreambuf_iterator<char>(scene)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("\"colmap-database\""), std::string::npos) << text;
  }

  // (b) The text model with the same database: the same map, number for number.
  const RunResult txt_db = sppnet("import colmap " + q("text") + " --images " + q("images") + " --database " +
                                  q("database.db") + " -o " + q("ws_txt_db"));
  ASSERT_EQ(txt_db.status, 0) << txt_db.output;
  for (const char* label : {"cameras", "points", "observations", "train views", "views with descriptors"}) {
    EXPECT_EQ(count_of(txt_db.output, label), count_of(bin.output, label)) << label << "\n" << txt_db.output;
  }
  EXPECT_NE(txt_db.output.find("keypoints per train view: "), std::string::npos);
  EXPECT_EQ(txt_db.output.substr(txt_db.output.find("keypoints per train view: ")).substr(0, 40),
            bin.output.substr(bin.output.find("keypoints per train view: ")).substr(0, 40));

  // (c) The text model alone: the import runs its own SIFT and associates it with COLMAP's observations. Its
  // detector is not COLMAP's, so only most observations find a keypoint within 2 px and some points drop out.
  const RunResult txt = sppnet("import colmap " + q("text") + " --images " + q("images") + " -o " + q("ws_txt") +
                               " --threads 2");
  ASSERT_EQ(txt.status, 0) << txt.output;
  EXPECT_EQ(count_of(txt.output, "train views"), views) << txt.output;
  EXPECT_GT(count_of(txt.output, "points"), points / 3) << txt.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(txt.output, m, std::regex("observations matched to a keypoint: ([0-9]+) of ([0-9]+)")))
      << txt.output;
  EXPECT_EQ(std::stol(m[2]), observations) << txt.output;
  EXPECT_GT(std::stol(m[1]), observations / 3) << txt.output;

  for (const auto& [ws, out] : {std::pair{"ws_bin", &bin}, std::pair{"ws_txt_db", &txt_db}, std::pair{"ws_txt", &txt}}) {
    const RunResult info = sppnet("info " + q(ws));
    ASSERT_EQ(info.status, 0) << info.output;
    EXPECT_EQ(count_of(info.output, "train views"), views) << info.output;
    EXPECT_EQ(count_of(info.output, "points"), count_of(out->output, "points")) << info.output;
  }
}

}  // namespace
}  // namespace sppnet::test
