// NVM files from an independent writer: COLMAP itself (`colmap model_converter --output_type NVM`) converts a
// SIMPLE_RADIAL model with a known k, written here by hand from the model's published equations (not with our
// conversion code). Its export writes absolute pixels and r = −k: the reader must find the corner origin, k1 = k,
// and reproject COLMAP's own measurements to within the series' remainder. Skipped when `colmap` is not on PATH.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/io/nvm.h"
#include "tests/support/temp_dir.h"

namespace sppnet::synth {
namespace {

using test::TempDir;

constexpr int kW = 640, kH = 480;
constexpr double kF = 520, kCx = kW / 2.0, kCy = kH / 2.0;

bool colmap_available() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }

// A ring of cameras looking at a cloud of points, as COLMAP's text model describes it: world→camera (q, t),
// SIMPLE_RADIAL pixels x = f·u·(1 + k·|u|²) + cx with u = (R·X + t).xy / z.
struct KnownModel {
  double k;
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Vector3d> t, points;
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> seen;  // per image: (point, pixel)

  explicit KnownModel(double k_) : k(k_) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Quaterniond r(Eigen::AngleAxisd(0.15 * i - 0.2, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitX()));
      q.push_back(r);
      t.push_back(Eigen::Vector3d(0.3 * i - 0.4, 0.1 * i, 0.2));
    }
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 5; ++b) points.push_back({-1.5 + 0.6 * a, -1.0 + 0.5 * b, 4.0 + 0.3 * ((a + b) % 3)});
    seen.resize(q.size());
    for (std::size_t i = 0; i < q.size(); ++i)
      for (std::size_t j = 0; j < points.size(); ++j) {
        const Eigen::Vector3d x = q[i] * points[j] + t[i];
        if (x.z() <= 0) continue;
        const Eigen::Vector2d u = x.head<2>() / x.z();
        const Eigen::Vector2d px = kF * u * (1 + k * u.squaredNorm()) + Eigen::Vector2d(kCx, kCy);
        if (px.x() > 0 && px.y() > 0 && px.x() < kW && px.y() < kH) seen[i].push_back({int(j), px});
      }
  }

  void write_text(const std::string& dir) const {
    std::ofstream cameras(dir + "/cameras.txt"), images(dir + "/images.txt"), pts(dir + "/points3D.txt");
    cameras.precision(17), images.precision(17), pts.precision(17);
    cameras << "1 SIMPLE_RADIAL " << kW << " " << kH << " " << kF << " " << kCx << " " << kCy << " " << k << "\n";
    std::vector<std::vector<std::pair<int, int>>> tracks(points.size());  // (image id, point2D index)
    for (std::size_t i = 0; i < q.size(); ++i) {
      images << i + 1 << " " << q[i].w() << " " << q[i].x() << " " << q[i].y() << " " << q[i].z() << " " << t[i].x()
             << " " << t[i].y() << " " << t[i].z() << " 1 img" << i << ".png\n";
      for (std::size_t s = 0; s < seen[i].size(); ++s) {
        images << (s ? " " : "") << seen[i][s].second.x() << " " << seen[i][s].second.y() << " "
               << seen[i][s].first + 1;
        tracks[std::size_t(seen[i][s].first)].push_back({int(i + 1), int(s)});
      }
      images << "\n";
    }
    for (std::size_t j = 0; j < points.size(); ++j) {
      pts << j + 1 << " " << points[j].x() << " " << points[j].y() << " " << points[j].z() << " 128 128 128 0.5";
      for (auto [image, index] : tracks[j]) pts << " " << image << " " << index;
      pts << "\n";
    }
  }
};

// The NVM COLMAP writes for the model (empty when the conversion failed: the test then fails saying so).
std::string colmap_nvm(const TempDir& dir, const KnownModel& model) {
  std::filesystem::create_directories(dir.file("model"));
  model.write_text(dir.file("model"));
  const std::string nvm = dir.file("model.nvm");
  const std::string cmd = "colmap model_converter --input_path '" + dir.file("model") + "' --output_path '" + nvm +
                          "' --output_type NVM > '" + dir.file("colmap.log") + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  return nvm;
}

class NvmColmap : public ::testing::TestWithParam<double> {
 protected:
  void SetUp() override {
    if (!colmap_available()) GTEST_SKIP() << "colmap is not installed (apt-get install colmap): NVM files from COLMAP untested";
  }
};

TEST_P(NvmColmap, ExportIsReadWithTheCornerOriginAndDimensionlessRadial) {
  TempDir dir;
  const KnownModel model(GetParam());
  const std::string nvm = colmap_nvm(dir, model);
  ASSERT_FALSE(nvm.empty()) << "colmap model_converter failed; see its log in " << dir.file("colmap.log");

  io::NvmReading reading;
  const Map m = io::read_nvm(nvm, io::same_size_for_all(kW, kH), io::NvmOrigin::detect, &reading);
  EXPECT_EQ(reading.origin, io::NvmOrigin::corner) << reading.reason;
  EXPECT_EQ(reading.reason.rfind("reprojection: ", 0), 0u) << reading.reason;
  // Our k2 = 3k² inverts VisualSFM's undistortion; COLMAP's lens has none: the difference, 3k²·|u|⁴ relative, is
  // at most a few tenths of a pixel at this image's edge and far less at the median.
  EXPECT_LT(reading.median_reprojection_px, 0.1);

  ASSERT_EQ(m.views.size(), model.q.size());
  ASSERT_EQ(m.points.size(), model.points.size());
  for (std::size_t i = 0; i < m.views.size(); ++i) {
    const View& v = m.views[i];
    EXPECT_EQ(v.name, "img" + std::to_string(i) + ".png");
    EXPECT_NEAR(v.intrinsics.k1, model.k, 1e-15);
    EXPECT_NEAR(v.intrinsics.k2, 3 * model.k * model.k, 1e-15);
    EXPECT_NEAR(v.intrinsics.fx, kF, 1e-9);
    EXPECT_NEAR(v.intrinsics.cx, kCx, 1e-12);
    EXPECT_LT((v.pose.translation() - model.t[i]).norm(), 1e-9) << "camera " << i;
    EXPECT_LT(v.pose.q.angularDistance(model.q[i]), 1e-9);
    EXPECT_EQ(v.keypoints.size(), model.seen[i].size());
  }
  // Every observation's keypoint is the pixel written to COLMAP's model: no origin shift, only the rounding of
  // COLMAP's export (6 significant digits, so 1e-3 px here). COLMAP writes the points in its own order: each is
  // found by position.
  std::size_t checked = 0;
  for (const MapPoint& p : m.points) {
    std::size_t same = model.points.size();
    for (std::size_t j = 0; j < model.points.size(); ++j)
      if ((model.points[j] - p.xyz).norm() < 1e-9) same = j;
    ASSERT_LT(same, model.points.size()) << "a point COLMAP was not given: " << p.xyz.transpose();
    for (const Observation& o : p.track) {
      const Keypoint& kp = m.views[o.view].keypoints[o.keypoint];
      for (const auto& [point, px] : model.seen[o.view]) {
        if (std::size_t(point) != same) continue;
        EXPECT_NEAR(kp.x, px.x(), 1e-3);
        EXPECT_NEAR(kp.y, px.y(), 1e-3);
        ++checked;
      }
    }
  }
  std::size_t written = 0;
  for (const auto& s : model.seen) written += s.size();
  EXPECT_EQ(checked, written);
}

INSTANTIATE_TEST_SUITE_P(K, NvmColmap, ::testing::Values(-0.08, 0.0, 0.05),
                         [](const auto& info) { return info.index == 0 ? std::string("barrel") : info.index == 1 ? std::string("none") : std::string("pincushion"); });

}  // namespace
}  // namespace sppnet::synth
