// Statistics of `sppnet eval` on hand-made numbers: medians of odd and even counts, inclusive thresholds,
// non-finite errors as failures, the CDF staircase.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "apps/evaluation/pose_metrics.h"

namespace sppnet::apps {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(PoseMetrics, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(median(std::vector<double>{3, 1, 2}), 2);
  EXPECT_EQ(median(std::vector<double>{4, 1, 3, 2}), 2.5);  // mean of the two middle values
  EXPECT_EQ(median(std::vector<double>{7}), 7);
  EXPECT_EQ(median(std::vector<double>{5, 1}), 3);
  EXPECT_THROW(median(std::vector<double>{}), std::invalid_argument);
}

TEST(PoseMetrics, Mean) {
  EXPECT_DOUBLE_EQ(mean(std::vector<double>{1, 2, 6}), 3);
  EXPECT_THROW(mean(std::vector<double>{}), std::invalid_argument);
}

TEST(PoseMetrics, SummaryAndInclusiveThresholds) {
  // Frame 0 sits exactly on the fine bounds, frame 1 just above them in rotation, frame 2 is far off in position
  // but not in rotation, frame 3 is coarse.
  const std::vector<double> pos{0.25, 0.1, 6.0, 3.0}, rot{2.0, std::nextafter(2.0, 3.0), 1.0, 9.0};
  const PoseMetrics m = pose_metrics(pos, rot);
  EXPECT_EQ(m.views, 4u);
  EXPECT_DOUBLE_EQ(m.median_position_m, (0.25 + 3.0) / 2);
  EXPECT_DOUBLE_EQ(m.median_rotation_deg, (std::nextafter(2.0, 3.0) + 2.0) / 2);
  EXPECT_DOUBLE_EQ(m.mean_position_m, (0.25 + 0.1 + 6.0 + 3.0) / 4);
  ASSERT_EQ(m.accuracy.size(), kStandardThresholds.size());
  EXPECT_EQ(m.accuracy[0].threshold.position_m, 0.25);
  EXPECT_EQ(m.accuracy[0].threshold.rotation_deg, 2);
  EXPECT_EQ(m.accuracy[0].frames, 1u);  // frame 0 only: ≤ is inclusive, frame 1 is over by one ulp
  EXPECT_EQ(m.accuracy[0].fraction, 0.25);
  EXPECT_EQ(m.accuracy[1].frames, 2u);  // frames 0 and 1
  EXPECT_EQ(m.accuracy[2].frames, 3u);  // all but frame 2 (6 m)
  EXPECT_EQ(m.accuracy[2].fraction, 0.75);
}

TEST(PoseMetrics, CustomThresholdsInOrder) {
  const std::vector<double> pos{1, 2}, rot{1, 2};
  const Threshold t[] = {{2, 2}, {0.5, 100}};
  const PoseMetrics m = pose_metrics(pos, rot, t);
  ASSERT_EQ(m.accuracy.size(), 2u);
  EXPECT_EQ(m.accuracy[0].fraction, 1.0);
  EXPECT_EQ(m.accuracy[1].fraction, 0.0);
}

TEST(PoseMetrics, NonFiniteErrorsCountAsFailures) {
  const std::vector<double> pos{1, kNaN, 2}, rot{1, 1, std::numeric_limits<double>::infinity()};
  const PoseMetrics m = pose_metrics(pos, rot, std::vector<Threshold>{{100, 100}});
  EXPECT_EQ(m.median_position_m, 2);  // NaN sorts last, as +∞
  EXPECT_EQ(m.median_rotation_deg, 1);
  EXPECT_EQ(m.mean_position_m, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.accuracy[0].frames, 1u);  // frame 0 only
}

TEST(PoseMetrics, RefusesMismatchedOrNoFrames) {
  EXPECT_THROW(pose_metrics(std::vector<double>{1, 2}, std::vector<double>{1}), std::invalid_argument);
  EXPECT_THROW(pose_metrics(std::vector<double>{}, std::vector<double>{}), std::invalid_argument);
}

TEST(PoseMetrics, CdfStaircase) {
  const std::vector<CdfPoint> c = cdf_points(std::vector<double>{0.3, 0.1});
  const std::vector<std::pair<double, double>> want{{0, 0}, {0.1, 0}, {0.1, 0.5}, {0.3, 0.5}, {0.3, 1}};
  ASSERT_EQ(c.size(), want.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c[i].error, want[i].first) << i;
    EXPECT_EQ(c[i].fraction, want[i].second) << i;
  }
}

TEST(PoseMetrics, CdfLeavesOutNonFiniteErrors) {
  const std::vector<CdfPoint> c = cdf_points(std::vector<double>{kNaN, 0.2, 0.1, kNaN});
  ASSERT_EQ(c.size(), 5u);  // 2 finite errors → 2·2 + 1 points
  EXPECT_EQ(c.back().error, 0.2);
  EXPECT_EQ(c.back().fraction, 0.5);  // of all 4 frames: the curve ends below 1
  EXPECT_EQ(cdf_points(std::vector<double>{}).size(), 1u);
}

}  // namespace
}  // namespace sppnet::apps
