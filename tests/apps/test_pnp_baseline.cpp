// The geometric baseline of `eval --baseline pnp` on a small synthetic map whose answers are known: map points with
// SIFT-like descriptors seen by two training views, and test views that see them from known poses (distorted
// pixels, sub-pixel noise, clutter and wrong matches among the keypoints).
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "apps/map_matcher.h"
#include "apps/pnp_baseline.h"
#include "synth/scene.h"

namespace sppnet::apps {
namespace {

using Descriptor = std::array<uint8_t, 128>;

synth::Intrinsics camera() {
  synth::Intrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = 520;
  K.fy = 510;
  K.cx = 321.5;
  K.cy = 238.25;
  K.k1 = -0.08;
  K.k2 = 0.02;
  return K;
}

synth::Pose pose(double yaw_deg, double pitch_deg, const Eigen::Vector3d& c) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
  return synth::Pose::from_qc(q, c);
}

struct Scene {
  std::mt19937 rng{7};
  synth::Map map;
  std::vector<Descriptor> descriptors;  // per point

  Descriptor random_descriptor() {
    std::uniform_int_distribution<int> value(0, 120);
    Descriptor d;
    for (uint8_t& v : d) v = uint8_t(value(rng));
    return d;
  }
  // The point's descriptor as another image sees it: a little noise on every entry.
  Descriptor seen(const Descriptor& d) {
    std::uniform_int_distribution<int> noise(-3, 3);
    Descriptor out;
    for (std::size_t i = 0; i < d.size(); ++i) out[i] = uint8_t(std::clamp(int(d[i]) + noise(rng), 0, 255));
    return out;
  }
  synth::Keypoint keypoint(const Eigen::Vector2d& px, const Descriptor& d) {
    synth::Keypoint k;
    k.x = px.x();
    k.y = px.y();
    k.scale = 2;
    k.descriptor = d;
    return k;
  }

  // `points` points in a box 4–9 m in front of the origin, each seen by both training views.
  explicit Scene(int points) {
    std::uniform_real_distribution<double> xy(-2.5, 2.5), z(4, 9);
    map.views.resize(2);
    map.views[0].pose = pose(-5, 0, {-0.5, 0, 0});
    map.views[1].pose = pose(5, 2, {0.5, 0.1, 0});
    for (synth::View& v : map.views) {
      v.intrinsics = camera();
      v.train = true;
    }
    while (int(map.points.size()) < points) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      synth::MapPoint p;
      p.xyz = X;
      const Descriptor d = random_descriptor();
      for (uint32_t v = 0; v < 2; ++v) {
        const auto px = synth::project(camera(), map.views[v].pose, X);
        if (!px) throw std::logic_error("a map point behind a training camera");
        p.track.push_back({v, uint32_t(map.views[v].keypoints.size())});
        map.views[v].keypoints.push_back(keypoint(*px, seen(d)));
      }
      map.points.push_back(p);
      descriptors.push_back(d);
    }
  }

  // A test view at `truth` seeing every `stride`-th point (pixel noise σ = `noise_px`), plus clutter: keypoints
  // with descriptors of no point, and keypoints of real points at wrong places (matches RANSAC must reject).
  synth::View test_view(const synth::Pose& truth, int stride, double noise_px, int clutter, int wrong) {
    synth::View v;
    v.name = "test.png";
    v.intrinsics = camera();
    v.pose = truth;
    v.test = true;
    std::normal_distribution<double> noise(0, noise_px);
    std::uniform_real_distribution<double> u(0, 640), w(0, 480);
    for (std::size_t i = 0; i < map.points.size(); i += std::size_t(stride)) {
      const auto px = synth::project(camera(), truth, map.points[i].xyz);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() > 640 || px->y() > 480) continue;
      v.keypoints.push_back(keypoint(*px + Eigen::Vector2d(noise(rng), noise(rng)), seen(descriptors[i])));
    }
    for (int i = 0; i < clutter; ++i) v.keypoints.push_back(keypoint({u(rng), w(rng)}, random_descriptor()));
    for (int i = 0; i < wrong; ++i) {
      v.keypoints.push_back(keypoint({u(rng), w(rng)}, seen(descriptors[std::size_t(i * 7 + 1) % descriptors.size()])));
    }
    std::shuffle(v.keypoints.begin(), v.keypoints.end(), rng);
    return v;
  }
};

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
