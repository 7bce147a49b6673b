// The source image's unmatched keypoints moved through the surface each lies on (synth/synthesis/surface_transfer.h):
// on two walls at different depths — which no one homography maps — every keypoint lands where its own wall sends
// it, with the projection's relative scale; a keypoint far from every map-point keypoint is left out; and the
// selection's angle and scale criteria, the occlusion test and the count limit apply as they do to map points.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "synth/synthesis/realism.h"
#include "synth/synthesis/surface_transfer.h"
#include "synth/synthesis/synthesizer.h"
#include "tests/synth/synthesis_fixture.h"

namespace sppnet::synth {
namespace {

using test::camera_at;
using test::candidate_at;
using test::MapBuilder;

// One camera before two walls of map points, the left at z = 4 and the right at z = 8, and unmatched keypoints of
// its image on both (scale 3), whose true 3-D places are kept; one more far from every map point's keypoint.
struct TwoWalls {
  MapBuilder b;
  std::vector<Eigen::Vector3d> hidden;  // per unmatched keypoint, in order
  std::size_t first_unmatched = 0;
  uint32_t lone = 0;                    // the keypoint with no map-point keypoint near it
  TwoWalls() {
    b.add_camera(camera_at({0, 0, 0}));
    for (double y = -1.6; y <= 1.6 + 1e-9; y += 0.2)
      for (double x = -2.4; x <= -0.2 + 1e-9; x += 0.2) b.add_point({x, y, 4});
    for (double y = -3.2; y <= 0.8 + 1e-9; y += 0.4)
      for (double x = 0.4; x <= 4.8 + 1e-9; x += 0.4) b.add_point({x, y, 8});
    View& src = b.map.views[0];
    first_unmatched = src.keypoints.size();
    auto add = [&](const Eigen::Vector3d& X) {
      const auto px = project(src.intrinsics, src.pose, X);
      Keypoint k;
      k.x = px->x();
      k.y = px->y();
      k.scale = 3;
      k.orientation = 0.25f;
      src.keypoints.push_back(k);
      hidden.push_back(X);
    };
    for (int i = 0; i < 12; ++i) add({-2.1 + 0.15 * i, -1.2 + 0.2 * std::sin(i), 4});  // between the left wall's points
    for (int i = 0; i < 12; ++i) add({0.7 + 0.3 * i, -2.5 + 0.3 * std::cos(i), 8});    // and the right wall's
    lone = uint32_t(src.keypoints.size());
    Keypoint k;  // the image's bottom-left corner: no map point projects within 40 px of it
    k.x = 5;
    k.y = 470;
    k.scale = 3;
    src.keypoints.push_back(k);
    hidden.push_back(Eigen::Vector3d::Zero());
  }
};

TEST(SurfaceTransfer, UnmatchedKeypointsOnTwoWallsAreEachPlacedOnTheirOwn) {
  const TwoWalls w;
  const auto points = surface_points(w.b.map, unmatched_keypoints(w.b.map));
  ASSERT_EQ(points.size(), 1u);
  std::set<uint32_t> placed;
  for (const SurfacePoint& s : points[0]) {
    ASSERT_GE(s.keypoint, w.first_unmatched);
    const Eigen::Vector3d truth = w.hidden[s.keypoint - w.first_unmatched];
    EXPECT_LT((s.X.cast<double>() - truth).norm(), 1e-3) << "keypoint " << s.keypoint;
    EXPECT_NEAR(s.scale_depth, 3 * truth.z() / 500, 1e-4);  // s · z / f
    placed.insert(s.keypoint);
  }
  EXPECT_EQ(placed.size(), 24u) << "every keypoint among a wall's points";
  EXPECT_FALSE(placed.count(w.lone)) << "a keypoint with no map-point keypoint near it stays out";
}

TEST(SurfaceTransfer, TheSynthesizerMovesThemWhereTheirWallSendsThemWithTheProjectionsScale) {
  const TwoWalls w;
  SynthesisOptions o;
  o.realism.descriptor_noise = o.realism.pixel_noise = false;
  o.realism.unmatched_through_surfaces = o.realism.unmatched_all = true;
  o.occlusion.enabled = false;
  o.threads = 1;
  const Pose target = camera_at({0.4, 0.1, 0.5}, 4);
  const CandidateResult r = Synthesizer(w.b.map, o).make(candidate_at(target));
  ASSERT_EQ(r.outcome, CandidateOutcome::kept);
  uint32_t inside = 0;  // of the 24 placed, those the target's image holds (the others leave it at its borders)
  for (std::size_t i = 0; i + 1 < w.hidden.size(); ++i) {
    const auto px = project(test::test_camera(), target, w.hidden[i]);
    inside += px && px->x() >= 0 && px->x() < 640 && px->y() >= 0 && px->y() < 480;
  }
  EXPECT_GE(inside, 18u);
  EXPECT_EQ(r.homography, inside);
  std::size_t checked = 0;
  for (const SynthKeypoint& k : r.view.keypoints) {
    if (k.kind != SynthKeypointKind::homography) continue;
    const Eigen::Vector3d X = w.hidden[k.copied().keypoint - w.first_unmatched];
    const auto expected = project(test::test_camera(), target, X);
    EXPECT_NEAR(k.x, expected->x(), 0.05);
    EXPECT_NEAR(k.y, expected->y(), 0.05);
    EXPECT_NEAR(k.scale, 3 * X.z() / target.to_camera(X).z(), 1e-3);  // s_j · (f / f) · (z_j / z_new)
    EXPECT_FLOAT_EQ(k.orientation, 0.25f);
    ++checked;
  }
  EXPECT_EQ(checked, r.homography);
  // The paper's count: at most as many as the random outliers (a quarter of the projected points).
  o.realism.unmatched_all = false;
  const CandidateResult limited = Synthesizer(w.b.map, o).make(candidate_at(target));
  EXPECT_EQ(limited.homography, std::min<uint32_t>(inside, limited.outliers));
}

TEST(SurfaceTransfer, TheAngleScaleOcclusionAndCountOfTheProjectionApply) {
  const TwoWalls w;
  const auto points = surface_points(w.b.map, unmatched_keypoints(w.b.map));
  const SelectionOptions sel;
  SynthRandom rng(3);
  auto count = [&](const Pose& pose, uint32_t limit, const SegmentBlocked& blocked = {}) {
    std::vector<SynthKeypoint> kps;
    const uint32_t n = add_surface_keypoints(kps, points[0], 0, w.b.map, test::test_camera(), pose, sel, limit, rng,
                                             blocked);
    EXPECT_EQ(n, kps.size());
    return n;
  };
  EXPECT_EQ(count(camera_at({0, 0, 0}), 0), 24u) << "the source pose itself sees all";
  // From 2.5 m to the side, looking back at the walls: the directions differ by more than 20°.
  EXPECT_EQ(count(camera_at({-3.2, 0, 1.5}, 35), 0), 0u);
  // Far behind: every keypoint's relative scale is under 1.25 px (3 px at 4 m seen from 16 m: 0.75 px; at 8 m from
  // 20 m: 1.2 px).
  EXPECT_EQ(count(camera_at({0, 0, -12}), 0), 0u);
  EXPECT_EQ(count(camera_at({0, 0, 0}), 0, [](const Eigen::Vector3f&, const Eigen::Vector3f&) { return true; }), 0u);
  std::vector<SynthKeypoint> five;
  EXPECT_EQ(add_surface_keypoints(five, points[0], 0, w.b.map, test::test_camera(), camera_at({0, 0, 0}), sel, 5, rng),
            5u);
  std::set<uint32_t> distinct;
  for (const SynthKeypoint& k : five) distinct.insert(k.copied().keypoint);
  EXPECT_EQ(distinct.size(), 5u) << "drawn without replacement";
}

}  // namespace
}  // namespace sppnet::synth
