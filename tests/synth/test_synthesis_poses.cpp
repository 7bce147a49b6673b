// Pose augmentation and pruning of repeats (paper §4.1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synth/synthesis/duplicate_filter.h"
#include "synth/synthesis/plane_fit.h"
#include "synth/synthesis/pose_augmentation.h"
#include "tests/synth/synthesis_fixture.h"

namespace sppnet::synth {
namespace {

TEST(PlaneFit, FindsTheTiltedPlaneOfATrajectoryDespiteOutliers) {
  // Centres on a plane tilted 20° about x, 1 cm noise, plus 15 % far outliers.
  const Eigen::Vector3d normal = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 200; ++i) pts.push_back(u(rng) * e1 + u(rng) * e2 + (4 + noise(rng)) * normal);
  for (int i = 0; i < 30; ++i) pts.push_back(u(rng) * e1 + u(rng) * e2 + (4 + 3 + std::abs(u(rng))) * normal);
  const Plane p = fit_plane_robust(pts, 0.1, Eigen::Vector3d::UnitZ());
  EXPECT_GT(p.normal.dot(normal), std::cos(0.5 * M_PI / 180));  // within 0.5°
  EXPECT_NEAR(p.offset, 4.0, 0.01);
  EXPECT_EQ(p.inliers, 200u);
}

TEST(PlaneFit, AStraightTrajectoryGetsThePlaneThroughItClosestToTheUpHint) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) pts.push_back({double(i), 0.5 * i, 1.6});
  const Plane p = fit_plane_robust(pts, 0.1, Eigen::Vector3d(0.1, 0, 1).normalized());
  EXPECT_NEAR(p.normal.dot(Eigen::Vector3d(1, 0.5, 0).normalized()), 0.0, 1e-9);  // contains the line
  EXPECT_GT(p.normal.z(), 0.99);
}

std::vector<View> ring_of_views(int n, double tilt_deg) {
  // Cameras on a horizontal circle (y down is "up" = −y), each looking outwards, the ring tilted about x.
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitX()));
  std::vector<View> views;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    View v;
    v.intrinsics = test::test_camera();
    Pose p = test::camera_at({5 * std::cos(a), 0, 5 * std::sin(a)}, 90 - a * 180 / M_PI);
    p.c = tilt * p.c;
    p.q = (p.q * tilt.conjugate()).normalized();
    v.pose = p;
    views.push_back(v);
  }
  return views;
}

TEST(PoseAugmentation, OutdoorShiftsStayOnTheGroundPlaneAndTurnAboutItsNormal) {
  const std::vector<View> views = ring_of_views(24, 10);
  AugmentationOptions o;
  o.outdoor = true;
  o.per_pose = 200;
  const Plane ground = ground_plane(views, 1.0);
  const std::vector<Candidate> cands = augment_poses(views, o, 1.0, 5);
  ASSERT_EQ(cands.size(), 24u * 200u);
  const Eigen::Vector3d e1 = ground.normal.unitOrthogonal(), e2 = ground.normal.cross(e1);
  double max_shift = 0, max_turn = 0, sum = 0, sum2 = 0;
  for (const Candidate& c : cands) {
    const Pose& src = views[c.source].pose;
    const Eigen::Vector3d d = c.pose.c - src.c;
    EXPECT_NEAR(d.dot(ground.normal), 0.0, 1e-9);
    max_shift = std::max({max_shift, std::abs(d.dot(e1)), std::abs(d.dot(e2))});
    sum += d.dot(e1);
    sum2 += d.dot(e1) * d.dot(e1);
    // The relative rotation (camera→world frames) is a turn about the normal.
    const Eigen::AngleAxisd rel((c.pose.q.conjugate() * src.q).normalized());
    if (rel.angle() > 1e-9) {
      EXPECT_GT(std::abs(rel.axis().dot(ground.normal)), 1 - 1e-6);
    }
    max_turn = std::max(max_turn, rel.angle() * 180 / M_PI);
  }
  EXPECT_LE(max_shift, 2.5);
  EXPECT_GT(max_shift, 2.45);  // the whole range is used
  EXPECT_LE(max_turn, 30.0 + 1e-9);
  EXPECT_GT(max_turn, 29.5);
  // Uniform on [−2.5, 2.5]: mean 0, variance 2.5²/3 (4 800 samples: a 4-σ band).
  const double n = double(cands.size()), mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(2.5 * 2.5 / 3 / n));
  EXPECT_NEAR(var, 2.5 * 2.5 / 3, 0.15);
}

TEST(PoseAugmentation, IndoorShiftsEveryAxisAndTurnsAboutRandomAxes) {
  const std::vector<View> views = ring_of_views(10, 0);
  AugmentationOptions o;
  o.outdoor = false;
  o.shift_m = 0.25;
  o.per_pose = 300;
  const std::vector<Candidate> cands = augment_poses(views, o, 1.0, 9);
  Eigen::Vector3d max_abs = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_sum2 = Eigen::Vector3d::Zero();
  double max_turn = 0;
  for (const Candidate& c : cands) {
    const Eigen::Vector3d d = c.pose.c - views[c.source].pose.c;
    max_abs = max_abs.cwiseMax(d.cwiseAbs());
    const Eigen::AngleAxisd rel((c.pose.q.conjugate() * views[c.source].pose.q).normalized());
    max_turn = std::max(max_turn, rel.angle() * 180 / M_PI);
    axis_sum2 += rel.axis().cwiseAbs2();
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(max_abs[i], 0.25);
    EXPECT_GT(max_abs[i], 0.24);
    EXPECT_NEAR(axis_sum2[i] / double(cands.size()), 1.0 / 3, 0.03);  // axes uniform on the sphere
  }
  EXPECT_LE(max_turn, 30.0 + 1e-9);
  EXPECT_GT(max_turn, 29.0);
}

TEST(PoseAugmentation, ShiftRangeIsInMetresWhateverTheModelUnit) {
  const std::vector<View> views = ring_of_views(8, 0);
  AugmentationOptions o;
  o.outdoor = false;
  o.per_pose = 100;
  double max_shift = 0;
  for (const Candidate& c : augment_poses(views, o, /*metres_per_unit=*/0.5, 1))
    max_shift = std::max(max_shift, (c.pose.c - views[c.source].pose.c).cwiseAbs().maxCoeff());
  EXPECT_LE(max_shift, 5.0);  // 2.5 m = 5 units
  EXPECT_GT(max_shift, 4.8);
}

TEST(PoseAugmentation, EachCandidateDependsOnlyOnItsSeed) {
  const std::vector<View> views = ring_of_views(6, 0);
  AugmentationOptions o;
  o.per_pose = 5;
  std::vector<View> fewer(views.begin(), views.begin() + 3);
  // Indoors (no fitted plane to change) the first views' candidates do not depend on the views after them.
  o.outdoor = false;
  const auto c = augment_poses(views, o, 1.0, 42), d = augment_poses(fewer, o, 1.0, 42);
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(c[i].pose, d[i].pose);
  EXPECT_FALSE(augment_poses(views, o, 1.0, 43)[0].pose == c[0].pose);
}

TEST(DuplicateFilter, DropsPosesWithinBothDistanceAndAngleOnly) {
  DuplicateFilter f(0.1, 1.0);
  const Pose base = test::camera_at({1, 2, 3});
  EXPECT_TRUE(f.add_unless_repeat(base));
  EXPECT_TRUE(f.repeats(test::camera_at({1.05, 2, 3.05}, 0.5)));  // 7 cm, 0.5°
  EXPECT_FALSE(f.repeats(test::camera_at({1.2, 2, 3})));           // 20 cm
  EXPECT_FALSE(f.repeats(test::camera_at({1.0, 2, 3}, 2.0)));      // 2°
  // Across a cell border (cells are 0.1 wide): 1.399 and 1.401 are neighbours.
  DuplicateFilter g(0.1, 1.0);
  g.add(test::camera_at({1.399, 0, 0}));
  EXPECT_TRUE(g.repeats(test::camera_at({1.401, 0, 0})));
}

}  // namespace
}  // namespace sppnet::synth
