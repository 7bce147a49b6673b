// Realism of synthetic views (paper §4): pixel noise, random outliers, homography keypoints, the outlier share
// from training, and the fill of uncovered cells; projection and visibility are in test_synthesis_views.cpp.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "synth/synthesis/realism.h"
#include "synth/synthesis/synthesizer.h"
#include "tests/synth/synthesis_fixture.h"

namespace sppnet::synth {
namespace {

using test::camera_at;
using test::candidate_at;
using test::exact_options;
using test::MapBuilder;

TEST(SynthesisRealism, TheHomographyMovesUnmatchedSourceKeypointsWhereThePlaneSendsThem) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  b.add_wall(5, -2.7, 2.7, -2.1, 2.1, 0.3);  // 19 × 15 map points on the plane z = 5
  // Unmatched keypoints of the source image: on the same plane, so a homography moves them exactly.
  std::vector<Eigen::Vector3d> hidden;
  View& src = b.map.views[0];
  const std::size_t first_unmatched = src.keypoints.size();
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d X(-2 + 0.13 * i, 1.5 * std::sin(i), 5);
    const auto px = project(src.intrinsics, src.pose, X);
    Keypoint k;
    k.x = px->x();
    k.y = px->y();
    k.scale = 3;
    src.keypoints.push_back(k);
    hidden.push_back(X);
  }
  SynthesisOptions o = exact_options();
  o.realism.outliers = true;
  o.occlusion.enabled = false;
  const Pose target = camera_at({0.5, 0.2, 0.3}, 5);
  const CandidateResult r = Synthesizer(b.map, o).make(candidate_at(target));
  ASSERT_EQ(r.outcome, CandidateOutcome::kept);
  EXPECT_EQ(r.outliers, uint32_t(std::lround(0.25 * r.projected)));
  ASSERT_GT(r.homography, 20u);
  std::size_t checked = 0;
  for (const SynthKeypoint& k : r.view.keypoints) {
    if (k.kind != SynthKeypointKind::homography) continue;
    ASSERT_GE(k.copied().keypoint, first_unmatched);
    const auto expected = project(src.intrinsics, target, hidden[k.copied().keypoint - first_unmatched]);
    EXPECT_NEAR(k.x, expected->x(), 0.05);
    EXPECT_NEAR(k.y, expected->y(), 0.05);
    ++checked;
  }
  EXPECT_EQ(checked, r.homography);

  // Under 50 shared inliers the step is skipped.
  MapBuilder few;
  few.add_camera(camera_at({0, 0, 0}));
  few.add_wall(5, -2.7, 2.7, -2.1, 2.1, 0.9);  // 7 × 5 = 35 points
  few.map.views[0].keypoints.push_back(src.keypoints.back());
  EXPECT_EQ(Synthesizer(few.map, o).make(candidate_at(target)).homography, 0u);
}

// One camera before a wall of map points, and 30 more keypoints of its image that no map point holds (scale 7,
// orientation 0.5); the wall's points' observations come first.
struct WallWithUnmatchedKeypoints {
  MapBuilder b;
  std::size_t first_unmatched = 0;
  WallWithUnmatchedKeypoints() {
    b.add_camera(camera_at({0, 0, 0}));
    b.add_wall(5, -2.7, 2.7, -2.1, 2.1, 0.3);
    View& src = b.map.views[0];
    first_unmatched = src.keypoints.size();
    for (int i = 0; i < 30; ++i) {
      Keypoint k;
      k.x = 10 + 20 * i;
      k.y = 100;
      k.scale = 7;
      k.orientation = 0.5f;
      src.keypoints.push_back(k);
    }
  }
};

TEST(SynthesisRealism, OutliersCopyMapObservationsOrWithTheOptionUnmatchedKeypoints) {
  WallWithUnmatchedKeypoints w;
  MapBuilder& b = w.b;
  const std::size_t first_unmatched = w.first_unmatched;
  SynthesisOptions o = exact_options();
  o.realism.outliers = true;
  o.occlusion.enabled = false;
  const Candidate c = candidate_at(camera_at({0.5, 0.2, 0.3}, 5));
  auto outliers_of = [&](const SynthesisOptions& opt) {
    const CandidateResult r = Synthesizer(b.map, opt).make(c);
    EXPECT_EQ(r.outcome, CandidateOutcome::kept);
    EXPECT_EQ(r.outliers, uint32_t(std::lround(0.25 * r.projected)));
    std::vector<SynthKeypoint> out;
    for (const SynthKeypoint& k : r.view.keypoints)
      if (k.kind == SynthKeypointKind::outlier) out.push_back(k);
    EXPECT_EQ(out.size(), r.outliers);
    return out;
  };
  for (const SynthKeypoint& k : outliers_of(o)) EXPECT_LT(k.copied().keypoint, first_unmatched);  // the paper's: map observations
  o.realism.unmatched_outlier_descriptors = true;
  const std::vector<SynthKeypoint> unmatched = outliers_of(o);
  ASSERT_FALSE(unmatched.empty());
  for (const SynthKeypoint& k : unmatched) {
    EXPECT_EQ(k.copied().view, 0u);
    EXPECT_GE(k.copied().keypoint, first_unmatched);
    EXPECT_EQ(k.scale, 7.0f);  // the copied keypoint's scale and orientation, at a random pixel
    EXPECT_EQ(k.orientation, 0.5f);
  }
}

TEST(SynthesisRealism, TheOutlierFractionFromTrainingGivesTheTrainingImagesShareOfKeypointsOutsideTheMap) {
  WallWithUnmatchedKeypoints w;
  const Map& map = w.b.map;
  const double tracked = double(w.first_unmatched), unmatched = double(map.views[0].keypoints.size()) - tracked;
  ASSERT_EQ(unmatched, 30);
  const double f = outlier_fraction_of_training(map);
  EXPECT_DOUBLE_EQ(f, 0.5 * unmatched / tracked);
  // Random outliers and as many homography keypoints, f of the projected points each: the training share again.
  EXPECT_DOUBLE_EQ(2 * f / (1 + 2 * f), unmatched / (tracked + unmatched));
  RealismOptions r;
  EXPECT_EQ(outlier_fraction_for(r, map), 0.25);  // the paper's, unless asked
  r.outlier_fraction_from_training = true;
  EXPECT_EQ(outlier_fraction_for(r, map), f);
  EXPECT_EQ(outlier_fraction_of_training(Map{}), 0.0);

  SynthesisOptions o = exact_options();
  o.realism.outliers = true;
  o.realism.outlier_fraction_from_training = true;
  o.occlusion.enabled = false;
  const CandidateResult c = Synthesizer(map, o).make(candidate_at(camera_at({0.5, 0.2, 0.3}, 5)));
  ASSERT_EQ(c.outcome, CandidateOutcome::kept);
  ASSERT_GT(c.projected, 100u);
  EXPECT_EQ(c.outliers, uint32_t(std::lround(f * c.projected)));
}

TEST(SynthesisRealism, CellsNoMapPointCoversAreFilledWithUnmatchedKeypointsAtTheCoveredCellsDensity) {
  WallWithUnmatchedKeypoints w;
  MapBuilder& b = w.b;
  const std::size_t first_unmatched = w.first_unmatched;
  const View& src = b.map.views[0];
  const Intrinsics& K = src.intrinsics;
  // Projected points in the left half only, two per covered cell of a 4 × 4 grid: the right half is uncovered.
  std::vector<VisiblePoint> projected;
  for (int cx = 0; cx < 2; ++cx)
    for (int cy = 0; cy < 4; ++cy)
      for (int i = 0; i < 2; ++i) {
        VisiblePoint v;
        v.point = 0;
        v.x = float((cx + 0.25 + 0.5 * i) * K.width / 4);
        v.y = float((cy + 0.5) * K.height / 4);
        projected.push_back(v);
      }
  SynthRandom rng(7);
  std::vector<SynthKeypoint> kps;
  const std::vector<KeypointRef> pool = keypoint_pool(unmatched_keypoints(b.map));
  ASSERT_EQ(pool.size(), 30u);
  EXPECT_EQ(add_uncovered_keypoints(kps, projected, 4, K, b.map, rng, pool), 16u);  // 8 cells × 2
  ASSERT_EQ(kps.size(), 16u);
  std::vector<int> per_cell(16, 0);
  for (const SynthKeypoint& k : kps) {
    EXPECT_EQ(k.kind, SynthKeypointKind::outlier);
    EXPECT_EQ(k.copied().view, 0u);
    EXPECT_GE(k.copied().keypoint, first_unmatched);  // a keypoint no map point holds
    EXPECT_EQ(k.scale, 7.0f);
    EXPECT_EQ(k.orientation, 0.5f);
    ASSERT_GE(k.x, K.width / 2.0);  // never in a covered cell
    ASSERT_LT(k.x, K.width);
    ASSERT_GE(k.y, 0);
    ASSERT_LT(k.y, K.height);
    ++per_cell[std::size_t(k.y * 4 / K.height) * 4 + std::size_t(k.x * 4 / K.width)];
  }
  for (int c = 0; c < 16; ++c) EXPECT_EQ(per_cell[c], c % 4 >= 2 ? 2 : 0) << "cell " << c;

  // At the pool's keypoints: only the uncovered cells where the copied image has unmatched keypoints get any, each
  // at its copied keypoint's own position, and no more than that cell holds.
  std::vector<SynthKeypoint> at;
  std::vector<int> pool_in_cell(16, 0);
  for (const KeypointRef& r : pool) {
    const Keypoint& k = b.map.views[r.view].keypoints[r.keypoint];
    ++pool_in_cell[std::size_t(k.y * 4 / K.height) * 4 + std::size_t(k.x * 4 / K.width)];
  }
  const uint32_t n = add_uncovered_keypoints(at, projected, 4, K, b.map, rng, pool, true);
  EXPECT_EQ(n, at.size());
  std::vector<int> at_cell(16, 0);
  for (const SynthKeypoint& k : at) {
    const Keypoint& copied = b.map.views[k.copied().view].keypoints[k.copied().keypoint];
    EXPECT_FLOAT_EQ(k.x, float(copied.x));
    EXPECT_FLOAT_EQ(k.y, float(copied.y));
    ++at_cell[std::size_t(k.y * 4 / K.height) * 4 + std::size_t(k.x * 4 / K.width)];
  }
  int expected = 0;
  for (int c = 0; c < 16; ++c) {
    const int want = c % 4 >= 2 ? std::min(2, pool_in_cell[c]) : 0;
    EXPECT_EQ(at_cell[c], want) << "cell " << c;
    expected += want;
  }
  EXPECT_EQ(int(n), expected);
  EXPECT_GT(n, 0u) << "the wall's unmatched keypoints lie in some uncovered cell";

  // Through the synthesizer: off by default (the paper's), counted apart from the outliers when on.
  SynthesisOptions o = exact_options();
  o.occlusion.enabled = false;
  const Candidate c = candidate_at(camera_at({0.5, 0.2, 0.3}, 5));
  const CandidateResult plain = Synthesizer(b.map, o).make(c);
  EXPECT_EQ(plain.uncovered, 0u);
  o.realism.uncovered_grid = 64;  // finer than the wall's points: some cells are uncovered
  const CandidateResult filled = Synthesizer(b.map, o).make(c);
  ASSERT_EQ(filled.outcome, CandidateOutcome::kept);
  EXPECT_GT(filled.uncovered, 0u);
  EXPECT_EQ(filled.outliers, 0u);
  EXPECT_EQ(filled.view.keypoints.size(), filled.projected + filled.uncovered);
}

TEST(SynthesisRealism, TheFillCopiesTheSourceImagesUnmatchedKeypointsOrWithTheOptionAnyImages) {
  MapBuilder b;
  for (int i = 0; i < 3; ++i) b.add_camera(camera_at({0.2 * i, 0, 0}));
  b.add_wall(5, -2.7, 2.7, -2.1, 2.1, 0.3);
  // Unmatched keypoints in views 0 and 1; view 2 has none.
  for (uint32_t v = 0; v < 2; ++v) {
    for (int i = 0; i < 30; ++i) {
      Keypoint k;
      k.x = 10 + 20 * i;
      k.y = 100;
      k.scale = 7;
      b.map.views[v].keypoints.push_back(k);
    }
  }
  SynthesisOptions o = exact_options();
  o.occlusion.enabled = false;
  o.realism.uncovered_grid = 64;  // finer than the wall's points: some cells are uncovered
  // The views the fill of a candidate made from `source` copies.
  auto copied_views = [&](uint32_t source) {
    const CandidateResult r = Synthesizer(b.map, o).make(candidate_at(camera_at({0.5, 0.2, 0.3}, 5), source));
    EXPECT_EQ(r.outcome, CandidateOutcome::kept);
    EXPECT_GT(r.uncovered, 20u);
    std::set<uint32_t> views;
    for (const SynthKeypoint& k : r.view.keypoints)
      if (k.kind == SynthKeypointKind::outlier) views.insert(k.copied().view);
    return views;
  };
  EXPECT_TRUE(o.realism.uncovered_from_source);  // the default
  EXPECT_EQ(copied_views(0), std::set<uint32_t>{0});
  EXPECT_EQ(copied_views(1), std::set<uint32_t>{1});
  EXPECT_EQ(copied_views(2), (std::set<uint32_t>{0, 1}));  // a source without unmatched keypoints: any image's
  o.realism.uncovered_from_source = false;
  EXPECT_EQ(copied_views(1), (std::set<uint32_t>{0, 1}));
}

TEST(SynthesisRealism, PixelNoiseHasUnitVarianceAndOutliersAQuarterOfTheProjectedPoints) {
  MapBuilder b;
  b.add_camera(camera_at({0, 0, 0}));
  b.add_wall(5, -3, 3, -2.2, 2.2, 0.1);
  SynthesisOptions exact = exact_options();
  exact.occlusion.enabled = false;
  SynthesisOptions noisy = exact;
  noisy.realism.pixel_noise = true;
  const Candidate c = candidate_at(camera_at({0.2, 0, 1.5}));
  const CandidateResult a = Synthesizer(b.map, exact).make(c), n = Synthesizer(b.map, noisy).make(c);
  ASSERT_EQ(a.outcome, CandidateOutcome::kept);
  double sum2 = 0;
  std::size_t matched = 0;
  for (const SynthKeypoint& k : n.view.keypoints) {
    for (const SynthKeypoint& e : a.view.keypoints) {
      if (e.observation().point != k.observation().point) continue;
      sum2 += (k.x - e.x) * (k.x - e.x) + (k.y - e.y) * (k.y - e.y);
      ++matched;
      break;
    }
  }
  ASSERT_GT(matched, 1000u);
  EXPECT_NEAR(sum2 / (2.0 * matched), 1.0, 0.1);
}

}  // namespace
}  // namespace sppnet::synth
