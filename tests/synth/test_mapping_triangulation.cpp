// Triangulation with known poses recovers known points (exactly without noise, to the noise's order with it),
// drops the observations that disagree, and refuses points without depth; the whole mapper recovers a known
// cloud from views whose keypoints are its projections.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "tests/support/mapping_fixture.h"
#include "synth/sfm/known_pose_mapper.h"
#include "synth/sfm/triangulation.h"

namespace sppnet::test {
namespace {

using synth::mapping::TriangulationFailure;

// Views on an arc around the cloud, keypoints at the exact projections of `points` (keypoint j = point j).
std::vector<synth::View> views_of(const std::vector<Eigen::Vector3d>& points, int count, double k1 = 0,
                                  double spread = 1.2) {
  std::vector<synth::View> views;
  for (int i = 0; i < count; ++i) {
    const double s = count > 1 ? double(i) / (count - 1) - 0.5 : 0;
    synth::View v;
    v.name = "v" + std::to_string(i);
    v.intrinsics = mapping_camera(k1);
    v.pose = look_at(spread * Eigen::Vector3d(2 * s, 0.25 * s, 0.4 * s * s), {0, 0, 8});
    v.train = true;
    for (const Eigen::Vector3d& X : points) {
      const auto px = synth::project(v.intrinsics, v.pose, X);
      synth::Keypoint k;
      k.x = px->x();
      k.y = px->y();
      v.keypoints.push_back(k);
    }
    views.push_back(v);
  }
  return views;
}

std::vector<synth::Observation> track_of(uint32_t point, int views) {
  std::vector<synth::Observation> t;
  for (int v = 0; v < views; ++v) t.push_back({static_cast<uint32_t>(v), point});
  return t;
}

TEST(MappingTriangulation, RecoversKnownPointsExactly) {
  for (double k1 : {0.0, -0.08}) {
    const auto points = point_cloud(40, 1);
    const auto views = views_of(points, 4, k1);
    for (uint32_t j = 0; j < points.size(); ++j) {
      const auto r = synth::mapping::triangulate_track(views, track_of(j, 4));
      ASSERT_TRUE(r.point) << j;
      EXPECT_LT((r.point->xyz - points[j]).norm(), 1e-7) << "k1 " << k1;
      EXPECT_EQ(r.point->track, track_of(j, 4));
      for (double e : r.point->reprojection_px) EXPECT_LT(e, 1e-6);
    }
  }
}

TEST(MappingTriangulation, NoisyObservationsGiveNearbyPointsAfterRefinement) {
  const auto points = point_cloud(60, 2);
  auto views = views_of(points, 5);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0, 0.5);
  for (synth::View& v : views) {
    for (synth::Keypoint& k : v.keypoints) {
      k.x += noise(rng);
      k.y += noise(rng);
    }
  }
  double total = 0;
  for (uint32_t j = 0; j < points.size(); ++j) {
    const auto r = synth::mapping::triangulate_track(views, track_of(j, 5));
    ASSERT_TRUE(r.point) << j;
    total += (r.point->xyz - points[j]).norm();
    // Gauss–Newton reaches the least-squares optimum: its residuals are at most the noise's order.
    for (double e : r.point->reprojection_px) EXPECT_LT(e, 2.0);
  }
  // Depth 6–10, baseline 2.4, f 500, σ 0.5 px: errors of a few centimetres.
  EXPECT_LT(total / points.size(), 0.08);
}

TEST(MappingTriangulation, DropsTheObservationThatDisagrees) {
  const auto points = point_cloud(10, 3);
  auto views = views_of(points, 4);
  views[2].keypoints[5].x += 25;  // a wrong match in view 2
  const auto r = synth::mapping::triangulate_track(views, track_of(5, 4));
  ASSERT_TRUE(r.point);
  EXPECT_EQ(r.point->track, (std::vector<synth::Observation>{{0, 5}, {1, 5}, {3, 5}}));
  EXPECT_LT((r.point->xyz - points[5]).norm(), 1e-6);

  // Two views whose rays miss each other (the keypoint moved across the epipolar line, the views being side by
  // side) leave too few once the worse is dropped: no point. Moved along the line, two views cannot tell.
  views[2].keypoints[5] = views_of(points, 4)[2].keypoints[5];
  views[2].keypoints[5].y += 25;
  const auto two = synth::mapping::triangulate_track(views, {{1, 5}, {2, 5}});
  EXPECT_FALSE(two.point);
  EXPECT_EQ(two.failure, TriangulationFailure::too_few_views);
}

TEST(MappingTriangulation, RefusesPointsBehindACameraOrWithoutDepth) {
  const auto points = point_cloud(5, 4);
  auto views = views_of(points, 3);
  // View 2 turned round: its keypoint of point 0 is where a point behind it would be seen; the others agree.
  views.push_back(views[1]);
  views[3].pose = look_at(views[1].pose.c + Eigen::Vector3d(0.2, 0, 0), {0, 0, -8});
  views[3].keypoints[0].x = 300;
  views[3].keypoints[0].y = 200;
  const auto r = synth::mapping::triangulate_track(views, {{0, 0}, {1, 0}, {2, 0}, {3, 0}});
  ASSERT_TRUE(r.point);
  EXPECT_EQ(r.point->track.size(), 3u);
  EXPECT_EQ(r.point->track.back().view, 2u);

  // Views 1 cm apart see a point 8 units away under far less than 2°.
  const auto close = views_of(points, 3, 0, 0.005);
  const auto small = synth::mapping::triangulate_track(close, track_of(1, 3));
  EXPECT_FALSE(small.point);
  EXPECT_EQ(small.failure, TriangulationFailure::small_angle);
  synth::mapping::TriangulationOptions any_angle;
  any_angle.min_angle_deg = 0;
  EXPECT_TRUE(synth::mapping::triangulate_track(close, track_of(1, 3), any_angle).point);
}

TEST(MappingMapper, RecoversAKnownCloudFromDescriptorsAndPoses) {
  std::mt19937 rng(5);
  const auto points = point_cloud(300, 6);
  std::vector<std::array<uint8_t, 128>> descriptors;
  for (std::size_t j = 0; j < points.size(); ++j) descriptors.push_back(random_descriptor(rng));
  auto views = views_of(points, 6);
  // Each view sees the points in its own order with its own descriptor noise, plus keypoints of nothing.
  std::vector<std::vector<uint32_t>> slot(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    std::vector<synth::Keypoint> shuffled;
    std::vector<uint32_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    slot[v].resize(points.size());
    for (uint32_t j : order) {
      synth::Keypoint k = views[v].keypoints[j];
      k.descriptor = perturbed(descriptors[j], 3, rng);
      slot[v][j] = static_cast<uint32_t>(shuffled.size());
      shuffled.push_back(k);
    }
    for (int c = 0; c < 100; ++c) {
      synth::Keypoint k;
      k.x = std::uniform_real_distribution<double>(0, 640)(rng);
      k.y = std::uniform_real_distribution<double>(0, 480)(rng);
      k.descriptor = random_descriptor(rng);
      shuffled.push_back(k);
    }
    views[v].keypoints = shuffled;
  }
  synth::mapping::MapperOptions options;
  options.pairs.neighbours = 3;
  options.threads = 2;
  synth::mapping::MapperCounts counts;
  std::size_t progress_calls = 0;
  const synth::Map map = synth::mapping::map_known_poses(views, options, &counts,
                                                         [&](std::size_t, std::size_t) { ++progress_calls; });
  EXPECT_EQ(map.views, views);
  EXPECT_EQ(progress_calls, counts.pairs);
  EXPECT_GE(counts.pairs, 9u);
  ASSERT_GE(map.points.size(), points.size() * 95 / 100);
  EXPECT_EQ(counts.points, map.points.size());
  for (const synth::MapPoint& p : map.points) {
    // Which true point it is: the one whose keypoint its first observation is.
    const synth::Observation& first = p.track.front();
    const auto j = static_cast<std::size_t>(
        std::find(slot[first.view].begin(), slot[first.view].end(), first.keypoint) - slot[first.view].begin());
    ASSERT_LT(j, points.size());
    EXPECT_LT((p.xyz - points[j]).norm(), 1e-6);
    for (const synth::Observation& o : p.track) EXPECT_EQ(o.keypoint, slot[o.view][j]);
  }
  EXPECT_LT(counts.median_reprojection_px, 1e-6);
  EXPECT_GT(counts.mean_track_length, 5.5);

  // The same map whatever the number of threads.
  options.threads = 1;
  EXPECT_EQ(synth::mapping::map_known_poses(views, options), map);
}

}  // namespace
}  // namespace sppnet::test
