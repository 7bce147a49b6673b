// Pair selection (distance and viewing angle), undistortion and the known-pose epipolar check, on known geometry.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "tests/support/mapping_fixture.h"
#include "synth/sfm/epipolar_verification.h"
#include "synth/sfm/pair_selection.h"
#include "synth/sfm/undistortion.h"

namespace sppnet::test {
namespace {

using synth::mapping::ImagePair;

// A camera at (x, 0, 0) looking along +z turned by `yaw_deg` about the vertical.
synth::Pose camera_at(double x, double yaw_deg = 0) {
  const double a = yaw_deg * std::numbers::pi / 180;
  return look_at({x, 0, 0}, {x + std::sin(a), 0, std::cos(a)});
}

TEST(MappingPairs, EachImageTakesItsNearestNeighbours) {
  std::vector<synth::Pose> poses;
  for (double x : {0.0, 1.0, 2.5, 4.5, 10.0}) poses.push_back(camera_at(x));
  synth::mapping::PairSelectionOptions options;
  options.neighbours = 1;
  // 0↔1, 1→0, 2→1, 3→2, 4→3.
  EXPECT_EQ(select_pairs(poses, options), (std::vector<ImagePair>{{0, 1}, {1, 2}, {2, 3}, {3, 4}}));
  options.neighbours = 2;
  // 0: 1, 2; 1: 0, 2; 2: 1, 3; 3: 2, 1; 4: 3, 2.
  EXPECT_EQ(select_pairs(poses, options),
            (std::vector<ImagePair>{{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}, {2, 4}, {3, 4}}));
  options.neighbours = 100;  // more than there are: every pair, each once
  EXPECT_EQ(select_pairs(poses, options).size(), 10u);
}

TEST(MappingPairs, ViewsThatLookTooDifferentlyAreSkipped) {
  // Image 1 is nearest to 0 but turned 61° from it; image 2 is farther and turned 59°.
  const std::vector<synth::Pose> poses = {camera_at(0), camera_at(0.5, 61), camera_at(1.0, 59)};
  synth::mapping::PairSelectionOptions options;
  options.neighbours = 1;
  const std::vector<ImagePair> pairs = select_pairs(poses, options);
  EXPECT_EQ(pairs, (std::vector<ImagePair>{{0, 2}, {1, 2}}));
  EXPECT_NEAR(synth::mapping::viewing_direction(poses[1]).dot(Eigen::Vector3d::UnitZ()),
              std::cos(61 * std::numbers::pi / 180), 1e-12);
  options.max_view_angle_deg = 62;
  EXPECT_EQ(select_pairs(poses, options), (std::vector<ImagePair>{{0, 1}, {1, 2}}));
  EXPECT_TRUE(select_pairs({}, options).empty());
  EXPECT_TRUE(select_pairs({camera_at(0)}, options).empty());
}

TEST(MappingUndistortion, InvertsTheCameraModel) {
  const synth::Intrinsics K = mapping_camera(-0.12);
  const synth::Pose pose = look_at({0.3, -0.2, 0}, {0, 0, 8});
  for (const Eigen::Vector3d& X : point_cloud(50, 3)) {
    const auto px = synth::project(K, pose, X);
    ASSERT_TRUE(px);
    const Eigen::Vector3d x = pose.to_camera(X);
    const Eigen::Vector2d u = synth::normalised_point(K, *px);
    EXPECT_NEAR(u.x(), x.x() / x.z(), 1e-10);
    EXPECT_NEAR(u.y(), x.y() / x.z(), 1e-10);
    const Eigen::Vector2d ideal = synth::mapping::undistorted_pixel(K, *px);
    EXPECT_NEAR(ideal.x(), K.fx * x.x() / x.z() + K.cx, 1e-7);
  }
  const synth::Intrinsics pinhole = mapping_camera();
  EXPECT_EQ(synth::mapping::undistorted_pixel(pinhole, {12.25, 400.5}), Eigen::Vector2d(12.25, 400.5));
}

class MappingEpipolar : public ::testing::TestWithParam<double> {};  // k1 of both cameras

TEST_P(MappingEpipolar, KeepsTrueMatchesAndRejectsMovedOnes) {
  const synth::Intrinsics Ka = mapping_camera(GetParam());
  synth::Intrinsics Kb = mapping_camera(GetParam());
  Kb.fx = 480;  // two different cameras
  const synth::Pose a = look_at({-0.6, 0.1, 0}, {0, 0, 8}), b = look_at({0.7, -0.2, 0.4}, {0.3, 0, 8});
  const Eigen::Matrix3d F = synth::mapping::fundamental_matrix(Ka, a, Kb, b);

  std::vector<Eigen::Vector2d> pa, pb, moved;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi);
  for (const Eigen::Vector3d& X : point_cloud(200, 5)) {
    pa.push_back(synth::mapping::undistorted_pixel(Ka, *synth::project(Ka, a, X)));
    pb.push_back(synth::mapping::undistorted_pixel(Kb, *synth::project(Kb, b, X)));
    // Moved 6 px across the epipolar line: the line's normal in image b is (F·x_a)₀,₁.
    const Eigen::Vector3d line = F * pa.back().homogeneous();
    moved.push_back(pb.back() + 6 * line.head<2>().normalized());
  }
  std::vector<synth::mapping::FeatureMatch> all;
  for (uint32_t i = 0; i < pa.size(); ++i) {
    EXPECT_LT(synth::mapping::sampson_distance(F, pa[i], pb[i]), 1e-6);
    // Moved across the line by d, the Sampson distance is at most d (part of the error is charged to image a)
    // and stays of that order.
    const double moved_distance = synth::mapping::sampson_distance(F, pa[i], moved[i]);
    EXPECT_GT(moved_distance, 3.0);
    EXPECT_LT(moved_distance, 6.0 + 1e-6);
    all.push_back({i, i});
  }
  EXPECT_EQ(synth::mapping::verify_epipolar(all, pa, pb, F), all);
  EXPECT_TRUE(synth::mapping::verify_epipolar(all, pa, moved, F).empty());

  // Shuffled partners: wrong matches, nearly all off their lines.
  std::vector<synth::mapping::FeatureMatch> wrong;
  for (uint32_t i = 0; i < pa.size(); ++i) wrong.push_back({i, static_cast<uint32_t>((i * 37 + 11) % pa.size())});
  EXPECT_LT(synth::mapping::verify_epipolar(wrong, pa, pb, F).size(), pa.size() / 10);
}

INSTANTIATE_TEST_SUITE_P(PinholeAndRadial, MappingEpipolar, ::testing::Values(0.0, -0.1));

TEST(MappingEpipolarDegenerate, CoincidentCentresConstrainNothingAndKeepNothing) {
  const synth::Intrinsics K = mapping_camera();
  const synth::Pose a = look_at({0, 0, 0}, {0, 0, 8}), b = look_at({0, 0, 0}, {1, 0, 8});
  const Eigen::Matrix3d F = synth::mapping::fundamental_matrix(K, a, K, b);
  EXPECT_LT(F.norm(), 1e-15);
  EXPECT_TRUE(std::isinf(synth::mapping::sampson_distance(F, {100, 100}, {120, 100})));
  EXPECT_TRUE(synth::mapping::verify_epipolar({{0, 0}}, {{100, 100}}, {{120, 100}}, F).empty());
}

}  // namespace
}  // namespace sppnet::test
