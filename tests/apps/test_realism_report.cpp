// The realism report on views built by hand, where every share is known: a synthetic view whose projected points
// lie on real keypoints (some 1 px off, some 3 px, some far), random outliers (left out of the headline shares),
// a fill keypoint on nothing, and cells filled in one view only.
#include <gtest/gtest.h>

#include "apps/evaluation/realism_report.h"

namespace sppnet::test {
namespace {

synth::Keypoint at(double x, double y, double scale = 2.0) {
  synth::Keypoint k;
  k.x = x, k.y = y, k.scale = scale;
  return k;
}

synth::View view(const std::string& name, std::vector<synth::Keypoint> keypoints) {
  synth::View v;
  v.name = name;
  v.intrinsics.width = 160;
  v.intrinsics.height = 160;
  v.keypoints = std::move(keypoints);
  return v;
}

TEST(RealismReport, CountsSharesByKindAndCellsAsBuilt) {
  // Real keypoints in the four 80×80 cells' upper-left one, and one in the lower-right cell.
  const synth::View real = view("images/test/a.png", {at(10, 10), at(20, 20), at(30, 30), at(40, 40), at(150, 150, 8)});
  synth::ViewsAtPoses s;
  // Projected: on (10,10) +1 px, on (20,20) +3 px, on (30,30) exactly, one far off in the upper-right cell.
  // One random outlier on (40,40) (left out of the headline shares), one homography keypoint on nothing, one fill
  // keypoint on nothing in the lower-left cell.
  s.views.push_back(view("images/test/a.png", {at(11, 10, 1), at(23, 20, 1), at(30, 30, 1), at(150, 10, 1),
                                               at(40, 40, 1), at(100, 60, 1), at(10, 150, 1)}));
  s.kind_counts.push_back({4, 1, 1, 1});
  const apps::RealismReport r = apps::measure_realism({real}, s, 2);
  ASSERT_EQ(r.views.size(), 1u);
  const apps::ViewRealism& v = r.views[0];
  EXPECT_EQ(v.real, 5u);
  EXPECT_EQ(v.synthetic, 7u);
  EXPECT_DOUBLE_EQ(v.projected_near_2px, 2.0 / 4);   // the exact one and the 1 px one
  EXPECT_DOUBLE_EQ(v.projected_near_4px, 3.0 / 4);   // and the 3 px one
  EXPECT_DOUBLE_EQ(v.kind_near_4px[1], 1.0);        // the outlier sits on a real keypoint
  EXPECT_DOUBLE_EQ(v.kind_near_4px[2], 0.0);
  EXPECT_DOUBLE_EQ(v.kind_near_4px[3], 0.0);
  EXPECT_DOUBLE_EQ(v.synthetic_near_4px, 3.0 / 6);  // the outlier left out: 3 of 4 + 0 + 0
  EXPECT_DOUBLE_EQ(v.real_near_4px, 3.0 / 5);       // (40,40) only the outlier covers, (150,150) nothing
  // Cells (2×2): real fills upper-left and lower-right; synthetic (no outliers) upper-left, upper-right, lower-left.
  EXPECT_DOUBLE_EQ(v.cell_jaccard, 1.0 / 4);
  // Scales: the real ones 2 and 8, the synthetic ones (outliers left out) all 1.
  ASSERT_EQ(r.real_scales.size(), std::size(apps::kScaleQuantiles));
  EXPECT_DOUBLE_EQ(r.real_scales.front(), 2.0);
  EXPECT_DOUBLE_EQ(r.real_scales.back(), 8.0);
  EXPECT_DOUBLE_EQ(r.synthetic_scales[2], 1.0);
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["median"]["projected_near_4px"], 0.75);
  EXPECT_EQ(j["median"]["kinds"]["fill"]["per_view"], 1.0);
  EXPECT_EQ(j["median"]["synthetic_keypoints"], 7.0);
  EXPECT_EQ(j["median"]["synthetic_keypoints_without_outliers"], 6.0);
  EXPECT_EQ(j["per_view"][0]["name"], "images/test/a.png");
  EXPECT_NE(r.csv().find("images/test/a.png,5,7,4,1,1,1,0.5000,0.7500"), std::string::npos) << r.csv();
  const std::vector<std::string> lines = apps::realism_summary_lines(j);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_NE(lines[1].find("5 real, 7 synthetic (6 without the random outliers)"), std::string::npos) << lines[1];
}

synth::Keypoint turned(double x, double y, double orientation, double scale = 2.0) {
  synth::Keypoint k = at(x, y, scale);
  k.orientation = orientation;
  return k;
}

// A projected point's orientation against the real keypoints of like scale within 2 px: the nearest of several
// orientations at one place, across the ±π seam, and none for a point whose only neighbour is of another scale.
TEST(RealismReport, ProjectedOrientationsAgainstLikeRealKeypointsNearby) {
  const synth::View real = view("images/test/a.png",
                                {turned(10, 10, 0.0), turned(10, 11, 1.0),    // one place, two orientations
                                 turned(50, 50, 3.1),                         // near +π
                                 turned(90, 90, 0.2, 8.0),                    // four times the scale
                                 turned(130, 130, 0.5)});
  synth::ViewsAtPoses s;
  s.views.push_back(view("images/test/a.png", {turned(11, 10, 0.9), turned(50, 51, -3.1),
                                               turned(90, 90, 0.2), turned(131, 130, 0.8)}));
  s.kind_counts.push_back({4, 0, 0, 0});
  const apps::RealismReport r = apps::measure_realism({real}, s, 2);
  ASSERT_EQ(r.views.size(), 1u);
  EXPECT_EQ(r.views[0].orientation_pairs, 3u);  // not the one of another scale
  // Angles 0.1 (to 1.0, not 0.9 to 0.0), 2π − 6.2 across the seam, 0.3: the median is 0.1 rad.
  EXPECT_NEAR(r.views[0].orientation_deg, 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(r.json()["median"]["orientation_deg"].get<double>(), 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NE(r.csv().find(",3,5.730\n"), std::string::npos) << r.csv();
}

TEST(RealismReport, KindsThatDoNotAddUpAreAnInternalFault) {
  synth::ViewsAtPoses s;
  s.views.push_back(view("a", {at(1, 1)}));
  s.kind_counts.push_back({2, 0, 0, 0});
  EXPECT_THROW(apps::measure_realism({view("a", {at(1, 1)})}, s, 2), std::logic_error);
}

}  // namespace
}  // namespace sppnet::test
