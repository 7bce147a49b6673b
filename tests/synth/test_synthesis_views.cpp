// Projection, selection and visibility of synthetic views (paper §4.2 and the occlusion reasoning); their realism
// (noise, outliers, homography keypoints, the fill) is in test_synthesis_realism.cpp.
#include <cmath>

#include <gtest/gtest.h>

#include "synth/synthesis/map_visibility.h"
#include "synth/synthesis/synthesizer.h"
#include "tests/synth/synthesis_fixture.h"

namespace sppnet::synth {
namespace {

using test::camera_at;
using test::candidate_at;
using test::exact_options;
using test::MapBuilder;

TEST(SynthesisNearCloud, ACandidateInsideOrTooNearTheCloudIsPruned) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  b.add_wall(5, -3, 3, -2, 2, 0.1);
  SynthesisOptions o = exact_options();
  o.occlusion.enabled = false;
  const Synthesizer s(b.map, o);
  EXPECT_EQ(s.make(candidate_at(camera_at({0, 0, 4.3}))).outcome, CandidateOutcome::near_cloud);  // 0.7 m away
  EXPECT_EQ(s.make(candidate_at(camera_at({0, 0, 3.5}))).outcome, CandidateOutcome::kept);        // 1.5 m away
  // Facing away from the wall at 0.7 m: the points are near but not in the frustum.
  EXPECT_NE(s.make(candidate_at(camera_at({0, 0, 4.3}, 180))).outcome, CandidateOutcome::near_cloud);
}

TEST(SynthesisSelection, APointSeen25DegreesOffIsRejectedAnd15DegreesOffKept) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  const Eigen::Vector3d X(0, 0, 5);
  ASSERT_EQ(b.add_point(X), 0u);
  const MapVisibility vis(b.map, SelectionOptions{});
  auto seen_from = [&](double deg) {
    const double a = deg * M_PI / 180;
    return vis.visible(test::test_camera(), camera_at(X - 5 * Eigen::Vector3d(std::sin(a), 0, std::cos(a)), deg));
  };
  EXPECT_EQ(seen_from(25).size(), 0u);
  EXPECT_EQ(seen_from(-25).size(), 0u);
  EXPECT_EQ(seen_from(15).size(), 1u);
  EXPECT_EQ(seen_from(19.5).size(), 1u);
}

TEST(SynthesisSelection, RelativeScaleIsObservedScaleTimesDepthRatioAndMustLieIn1_25To120) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  ASSERT_EQ(b.add_point({0, 0, 5}, /*scale=*/4.0), 0u);
  const MapVisibility vis(b.map, SelectionOptions{});
  const Intrinsics K = test::test_camera();
  auto at_depth = [&](double d) { return vis.visible(K, camera_at({0, 0, 5 - d})); };
  ASSERT_EQ(at_depth(2).size(), 1u);
  EXPECT_NEAR(at_depth(2)[0].scale, 4.0 * 5 / 2, 1e-4);    // 10 px
  EXPECT_NEAR(at_depth(15)[0].scale, 4.0 * 5 / 15, 1e-4);  // 1.33 px, just kept
  EXPECT_EQ(at_depth(20).size(), 0u);                      // 1.0 px < 1.25
  EXPECT_EQ(at_depth(0.1).size(), 0u);                     // 200 px > 120
  EXPECT_NEAR(at_depth(0.17)[0].scale, 4.0 * 5 / 0.17, 1e-3);  // 117.6 px, kept
  // The focal length enters as f_new / f_obs: a camera with twice the focal length sees it twice as big.
  Intrinsics K2 = K;
  K2.fx = K2.fy = 1000;
  EXPECT_NEAR(vis.visible(K2, camera_at({0, 0, 3}))[0].scale, 4.0 * 5 / 2 * 2, 1e-4);
}

TEST(SynthesisSelection, DescriptorAndOrientationComeFromTheNearestObservingCamera) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  b.add_camera(camera_at({0.4, 0, 2}));
  ASSERT_EQ(b.add_point({0, 0, 5}), 0u);
  b.map.views[1].keypoints[0].orientation = 1.25;
  const MapVisibility vis(b.map, SelectionOptions{});
  const auto near_second = vis.visible(test::test_camera(), camera_at({0.3, 0, 2.5}));
  ASSERT_EQ(near_second.size(), 1u);
  EXPECT_EQ(b.map.points[0].track[near_second[0].track_index].view, 1u);
  EXPECT_FLOAT_EQ(near_second[0].orientation, 1.25f);
  const auto near_first = vis.visible(test::test_camera(), camera_at({0, 0, -0.5}));
  ASSERT_EQ(near_first.size(), 1u);
  EXPECT_EQ(b.map.points[0].track[near_first[0].track_index].view, 0u);
}

TEST(SynthesisSelection, ARandomObservationIsAnyThatPassesDrawnEvenlyAndTheSameForTheSameSeed) {
  MapBuilder b;
  const Eigen::Vector3d X(0, 0, 5);
  b.add_camera(camera_at({0, 0, 0}));
  b.add_camera(camera_at({0.4, 0, 2}));
  b.add_camera(camera_at({-0.5, 0, 1}));
  b.add_camera(camera_at(X - 5 * Eigen::Vector3d(std::sin(0.6), 0, std::cos(0.6)), 0.6 * 180 / M_PI));  // 34° off
  ASSERT_EQ(b.add_point(X), 0u);
  SelectionOptions random;
  random.random_observation = true;
  const MapVisibility vis(b.map, random);
  const Intrinsics K = test::test_camera();
  const Pose at = camera_at({0.1, 0, 0.5});
  std::vector<int> drawn(4, 0);
  for (uint64_t seed = 0; seed < 600; ++seed) {
    const auto seen = vis.visible(K, at, {}, seed);
    ASSERT_EQ(seen.size(), 1u);
    const uint32_t view = b.map.points[0].track[seen[0].track_index].view;
    ++drawn[view];
    // The scale is the chosen observation's: its depth over the new view's (the focal lengths are equal).
    EXPECT_NEAR(seen[0].scale, b.map.views[view].keypoints[0].scale * (5 - b.map.views[view].pose.c.z()) / 4.5, 1e-3);
    EXPECT_EQ(vis.visible(K, at, {}, seed)[0].track_index, seen[0].track_index) << "the same seed, the same draw";
  }
  for (int v = 0; v < 3; ++v) EXPECT_NEAR(drawn[v], 200, 45) << "view " << v;
  EXPECT_EQ(drawn[3], 0) << "seen 34° off the new view: it fails the angle criterion";
  // The paper's choice ignores the seed: the nearest camera, (0, 0, 0), 0.51 m away.
  const MapVisibility nearest(b.map, SelectionOptions{});
  for (uint64_t seed = 0; seed < 5; ++seed)
    EXPECT_EQ(b.map.points[0].track[nearest.visible(K, at, {}, seed)[0].track_index].view, 0u);
}

// The observation's pixel direction at angle `orientation`, as the world step it stands for at X (depth z in the
// observing view): by finite differences through the pinhole, independent of the code under test.
Eigen::Vector3d world_step(const View& v, const Eigen::Vector3d& X, double orientation) {
  const Eigen::Vector3d Xc = v.pose.to_camera(X);
  const auto px = project(v.intrinsics, v.pose, X);
  const double h = 1e-3, u = px->x() + h * std::cos(orientation), w = px->y() + h * std::sin(orientation);
  const Eigen::Vector3d stepped_camera(Xc.z() * (u - v.intrinsics.cx) / v.intrinsics.fx,
                                       Xc.z() * (w - v.intrinsics.cy) / v.intrinsics.fy, Xc.z());
  return v.pose.rotation().transpose() * (stepped_camera - v.pose.translation()) - X;
}

TEST(SynthesisSelection, ATransferredOrientationTurnsWithTheViewsRollAndFollowsTheProjection) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  const Eigen::Vector3d X(0.6, -0.4, 5);
  ASSERT_EQ(b.add_point(X), 0u);
  const double theta = 0.4;
  b.map.views[0].keypoints[0].orientation = theta;
  SelectionOptions transfer;
  transfer.transfer_orientation = true;
  const MapVisibility copying(b.map, SelectionOptions{}), transferring(b.map, transfer);
  const Intrinsics K = test::test_camera();

  // The same camera rolled 25° about its optical axis: every image direction turns by 25° (x right, y down).
  Pose rolled = camera_at({0, 0, 0});
  const double roll = 25 * M_PI / 180;
  rolled.q = Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ())) * rolled.q;
  ASSERT_EQ(transferring.visible(K, rolled).size(), 1u);
  EXPECT_NEAR(transferring.visible(K, rolled)[0].orientation, theta + roll, 1e-5);
  EXPECT_FLOAT_EQ(copying.visible(K, rolled)[0].orientation, float(theta));  // the paper's copy ignores the roll
  // Unmoved, the orientation is the observation's either way.
  EXPECT_NEAR(transferring.visible(K, camera_at({0, 0, 0}))[0].orientation, theta, 1e-5);

  // Moved and turned: the direction in which the observation's step lands in the new image.
  Pose moved = camera_at({0.5, 0.3, 1.0}, 12);
  moved.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 0, 1).normalized())) * moved.q;
  const auto seen = transferring.visible(K, moved);
  ASSERT_EQ(seen.size(), 1u);
  const Eigen::Vector2d d = *project(K, moved, X + world_step(b.map.views[0], X, theta)) - *project(K, moved, X);
  EXPECT_NEAR(seen[0].orientation, std::atan2(d.y(), d.x()), 1e-3);
  EXPECT_GT(std::abs(seen[0].orientation - theta), 0.1) << "the change of view turns it";
}

// A far wall at z = 6 and a small dense occluder patch at z = 3 in front of its middle.
MapBuilder wall_behind_patch() {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  b.add_camera(camera_at({0.3, 0, 0}));
  b.add_wall(6, -3, 3, -2.2, 2.2, 0.1);
  b.add_wall(3, -0.5, 0.5, -0.5, 0.5, 0.05);
  return b;
}

std::size_t far_points_in(const Map& map, const SyntheticView& v, double lo, double hi) {
  std::size_t n = 0;
  for (const SynthKeypoint& k : v.keypoints) {
    const Eigen::Vector3d& X = map.points[k.observation().point].xyz;
    const double r = std::max(std::abs(X.x()), std::abs(X.y()));
    n += X.z() > 5 && r >= lo && r < hi;
  }
  return n;
}

TEST(SynthesisOcclusion, APointBehindAWallIsNotProjectedAndIsWithoutOcclusion) {
  const MapBuilder b = wall_behind_patch();
  SynthesisOptions o = exact_options();
  const Candidate c = candidate_at(camera_at({0, 0, 0.2}));
  const CandidateResult on = Synthesizer(b.map, o).make(c);
  o.occlusion.enabled = false;
  const CandidateResult off = Synthesizer(b.map, o).make(c);
  ASSERT_EQ(on.outcome, CandidateOutcome::kept);
  ASSERT_EQ(off.outcome, CandidateOutcome::kept);
  // The patch's shadow on the far wall reaches |x|, |y| ≈ 1.0 from this centre.
  EXPECT_EQ(far_points_in(b.map, on.view, 0, 0.8), 0u);
  EXPECT_GT(far_points_in(b.map, off.view, 0, 0.8), 200u);
  EXPECT_GT(on.occluded, 200u);
  // Outside the shadow the surface does not hide its own points.
  EXPECT_EQ(far_points_in(b.map, on.view, 1.3, 10), far_points_in(b.map, off.view, 1.3, 10));
  EXPECT_GT(far_points_in(b.map, on.view, 1.3, 10), 100u);
}

TEST(SynthesisOcclusion, ACandidateInsideAClosedStructureIsPruned) {
  // A 4 m box centred at (0, 0, 10), each face observed by the camera in front of it, so its discs face outwards.
  MapBuilder b;
  const Eigen::Vector3d centre(0, 0, 10);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const uint32_t cam = b.add_camera(test::look_at(centre + 9 * n, centre));
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (double s = -2; s <= 2.001; s += 0.2)
        for (double t = -2; t <= 2.001; t += 0.2) {
          Eigen::Vector3d X = centre + 2 * n;
          X[u] += s;
          X[w] += t;
          b.add_point(X, 4.0, 3, {cam});
        }
    }
  }
  SynthesisOptions o = exact_options();
  const Synthesizer s(b.map, o);
  EXPECT_EQ(s.make(candidate_at(camera_at(centre))).outcome, CandidateOutcome::inside);
  EXPECT_EQ(s.make(candidate_at(camera_at(centre + Eigen::Vector3d(0.5, 0.3, -0.4), 40))).outcome,
            CandidateOutcome::inside);
  EXPECT_NE(s.make(candidate_at(camera_at({0, 0, 1}))).outcome, CandidateOutcome::inside);
  o.occlusion.enabled = false;
  EXPECT_NE(Synthesizer(b.map, o).make(candidate_at(camera_at(centre))).outcome, CandidateOutcome::inside);
}

TEST(SynthesisSpread, AViewWithThreeFilledBinsIsDroppedAndFourKept) {
  auto with_bins = [](std::vector<Eigen::Vector2d> pixels) {
    MapBuilder b;
    b.add_camera(camera_at({0, 0, 0}));
    for (const auto& px : pixels) b.add_point({(px.x() - 320) / 500 * 5, (px.y() - 240) / 500 * 5, 5});
    SynthesisOptions o = exact_options();
    o.occlusion.enabled = false;
    return Synthesizer(b.map, o).make(candidate_at(camera_at({0, 0, 0}))).outcome;
  };
  // 4 × 4 bins of 160 × 120 px; several points in one bin count once.
  EXPECT_EQ(with_bins({{80, 60}, {90, 70}, {240, 60}, {80, 180}}), CandidateOutcome::spread);
  EXPECT_EQ(with_bins({{80, 60}, {240, 60}, {80, 180}, {600, 450}}), CandidateOutcome::kept);
}

}  // namespace
}  // namespace sppnet::synth
