// The geometric baseline of `eval --baseline pnp` on a small synthetic map whose answers are known
// (pnp_test_scene.h): poses recovered, the ratio test's rivals, failures, parallel runs.
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "apps/evaluation/map_matcher.h"
#include "apps/evaluation/pnp_baseline.h"
#include "tests/support/pnp_test_scene.h"
#include "synth/core/scene.h"

namespace sppnet::apps {
namespace {

using test::camera;
using test::Descriptor;
using test::pose;
using Scene = test::PnpScene;

TEST(PnpBaseline, RecoversAKnownPoseOffThePath) {
  Scene s(300);
  const synth::Pose truth = pose(20, -4, {1.2, -0.3, 0.6});  // beside the training path and turned 20°
  const synth::View view = s.test_view(truth, 2, 0.25, 60, 25);
  const MapMatcher matcher(s.map);
  EXPECT_EQ(matcher.descriptors(), 600u) << "every observation's descriptor";
  const PnpLocalization r = localize_with_pnp(matcher, s.map, view);
  ASSERT_TRUE(r.localized);
  EXPECT_LT(synth::position_error(truth, r.pose), 0.01);
  EXPECT_LT(synth::rotation_error_deg(truth, r.pose), 0.1);
  EXPECT_GE(r.matches, 100u);
  EXPECT_LE(r.matches, 175u + 25u) << "at most one match per point";
  EXPECT_GE(r.inliers, 100u);
  EXPECT_LE(r.inliers + 20, r.matches) << "the wrong matches are no inliers";
}

TEST(PnpBaseline, RatioTestRivalsAreOtherPointsOnly) {
  Scene s(40);
  const MapMatcher matcher(s.map);
  // Each point's two descriptors are near twins: a keypoint seeing point 3 matches it, though its two nearest
  // descriptors are about equally close.
  synth::View v;
  v.keypoints.push_back(s.keypoint({10, 10}, s.seen(s.descriptors[3])));
  std::vector<DescriptorMatch> m = matcher.match(v);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].point, 3u);
  EXPECT_EQ(m[0].keypoint, 0u);

  // Two points with one descriptor are ambiguous: no match. Two keypoints of one point: only the closer stays.
  for (const synth::Observation& o : s.map.points[5].track) {
    s.map.views[o.view].keypoints[o.keypoint].descriptor = s.seen(s.descriptors[6]);
  }
  const MapMatcher twins(s.map);
  v.keypoints = {s.keypoint({1, 1}, s.seen(s.descriptors[6])), s.keypoint({2, 2}, s.seen(s.descriptors[3])),
                 s.keypoint({3, 3}, s.descriptors[3])};
  m = twins.match(v);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].point, 3u);
  EXPECT_EQ(m[0].keypoint, 2u) << "the exact copy is closer than the noisy one";

  // A point seen in many views fills every first neighbour with its own descriptors: still no rival of itself.
  for (int i = 0; i < 14; ++i) {
    s.map.points[7].track.push_back({0, uint32_t(s.map.views[0].keypoints.size())});
    s.map.views[0].keypoints.push_back(s.keypoint({5, 5}, s.seen(s.descriptors[7])));
  }
  const MapMatcher long_track(s.map);
  v.keypoints = {s.keypoint({1, 1}, s.seen(s.descriptors[7]))};
  m = long_track.match(v);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].point, 7u);

  // Keypoints without descriptors take no part.
  v.keypoints = {s.keypoint({1, 1}, Descriptor{})};
  EXPECT_TRUE(matcher.match(v).empty());
}

TEST(PnpBaseline, ViewsWithoutMatchesAreFailures) {
  Scene s(120);
  const MapMatcher matcher(s.map);
  synth::View empty;
  empty.intrinsics = camera();
  PnpLocalization r = localize_with_pnp(matcher, s.map, empty);
  EXPECT_FALSE(r.localized);
  EXPECT_EQ(r.matches, 0u);
  EXPECT_EQ(r.inliers, 0u);

  const synth::View clutter = s.test_view(pose(0, 0, {0, 0, 0}), 1000, 0, 200, 0);  // one real point, 200 strangers
  r = localize_with_pnp(matcher, s.map, clutter);
  EXPECT_FALSE(r.localized);
  EXPECT_LT(r.matches, 12u);

  const synth::View wrong = s.test_view(pose(0, 0, {0, 0, 0}), 1000, 0, 0, 40);  // matches at random places
  r = localize_with_pnp(matcher, s.map, wrong);
  EXPECT_GE(r.matches, 12u);
  EXPECT_FALSE(r.localized) << r.inliers << " inliers of random matches";
}

TEST(PnpBaseline, ParallelRunEqualsOneViewAtATime) {
  Scene s(200);
  std::vector<synth::View> views;
  for (int i = 0; i < 6; ++i) views.push_back(s.test_view(pose(4.0 * i, 1, {0.2 * i, 0, 0.1 * i}), 2, 0.5, 30, 20));
  synth::View empty;
  views.push_back(empty);
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  const MapMatcher matcher(s.map);
  const std::vector<PnpLocalization> all = localize_views_with_pnp(matcher, s.map, inputs);
  const std::vector<PnpLocalization> again = localize_views_with_pnp(MapMatcher(s.map), s.map, inputs);
  ASSERT_EQ(all.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const PnpLocalization one = localize_with_pnp(matcher, s.map, views[i]);
    EXPECT_EQ(all[i].localized, i < 6) << i;
    EXPECT_EQ(all[i].localized, one.localized) << i;
    EXPECT_EQ(all[i].matches, one.matches) << i;
    EXPECT_EQ(all[i].inliers, one.inliers) << i;
    EXPECT_EQ(all[i].pose, one.pose) << i;
    EXPECT_EQ(again[i].pose, one.pose) << i << ": a rebuilt index gives the same answer";
    if (i < 6) {
      EXPECT_LT(synth::position_error(views[i].pose, all[i].pose), 0.02) << i;
    }
  }
}

TEST(PnpBaseline, MapWithoutDescriptorsIsRefused) {
  Scene s(20);
  for (synth::View& v : s.map.views) {
    for (synth::Keypoint& k : v.keypoints) k.descriptor = {};
  }
  EXPECT_THROW(MapMatcher{s.map}, std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::apps
