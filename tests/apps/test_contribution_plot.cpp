// The contribution map's drawing (apps/report/contribution_plot.h) on hand-made keypoints with known units: marker
// centres carry the colour map's colours, radii follow sqrt(units), dropped keypoints are single grey pixels, the
// image is kept as it was elsewhere and the legend strip sits below it.
#include "apps/report/contribution_plot.h"

#include <cstdint>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace sppnet::apps {
namespace {

synth::Keypoint at(double x, double y) {
  synth::Keypoint k;
  k.x = x, k.y = y, k.scale = 2;
  return k;
}

cv::Vec3b px(const cv::Mat& m, int x, int y) { return m.at<cv::Vec3b>(y, x); }

const cv::Vec3b kBackground{50, 50, 50};

// 64×48 grey image, grid 4 (cells 16×12: max radius 6). A: 100 units (radius 6), B: 25 (radius 3), C: kept but
// 0 units (radius 2, the bar's 0 colour), D: not kept (a grey pixel).
struct Case {
  cv::Mat image{48, 64, CV_8UC1, cv::Scalar(50)};
  std::vector<synth::Keypoint> keypoints{at(8.5, 6.5), at(40.2, 30.7), at(56.9, 40.1), at(24.5, 40.5)};
  std::vector<int32_t> units{100, 25, 0, 0};
  std::vector<uint8_t> kept{1, 1, 1, 0};
  ContributionPlotInput input(bool grid_lines = false) {
    return {&image, keypoints, units, kept, 4, grid_lines, "view.png  c = (1, 2, 3)"};
  }
};

TEST(ContributionColour, RampEndsAndClamps) {
  EXPECT_EQ(contribution_colour(0), cv::Vec3b(84, 1, 68));      // BGR of viridis' dark violet
  EXPECT_EQ(contribution_colour(1), cv::Vec3b(37, 231, 253));   // and its yellow
  EXPECT_EQ(contribution_colour(0.25), cv::Vec3b(139, 82, 59)); // an anchor, exactly
  EXPECT_EQ(contribution_colour(-3), contribution_colour(0));
  EXPECT_EQ(contribution_colour(7), contribution_colour(1));
  // Brightness rises along the ramp (a perceptual map reads low → high).
  double last = -1;
  for (int i = 0; i <= 20; ++i) {
    const cv::Vec3b c = contribution_colour(i / 20.0);
    const double luma = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
    EXPECT_GT(luma, last) << i;
    last = luma;
  }
}

TEST(ContributionPlot, MarkersCarryTheirUnits) {
  Case c;
  const cv::Mat out = plot_contributions(c.input());
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.cols, 64);
  EXPECT_EQ(out.rows, 48 + kStripHeight) << "the image, then the legend strip below it";

  // A: the most units, the top of the map, radius 6 with a black outline.
  EXPECT_EQ(px(out, 8, 6), contribution_colour(1));
  EXPECT_EQ(px(out, 8 + 5, 6), contribution_colour(1));
  EXPECT_EQ(px(out, 8 + 6, 6), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(px(out, 8 + 8, 6), kBackground);
  // B: a quarter of A's units, half its radius (3, no outline), a quarter up the map (min 0, max 100).
  EXPECT_EQ(px(out, 40, 30), contribution_colour(0.25));
  EXPECT_EQ(px(out, 40 + 3, 30), contribution_colour(0.25));
  EXPECT_EQ(px(out, 40 + 5, 30), kBackground);
  // C: kept with no units: the smallest disc (radius 2) in the map's 0 colour.
  EXPECT_EQ(px(out, 56, 40), contribution_colour(0));
  EXPECT_EQ(px(out, 56 + 2, 40), contribution_colour(0));
  EXPECT_EQ(px(out, 56 + 3, 40), kBackground);
  // D: not its cell's choice: one grey pixel, its neighbours untouched.
  EXPECT_EQ(px(out, 24, 40), kDroppedColour);
  EXPECT_EQ(px(out, 25, 40), kBackground);
  EXPECT_EQ(px(out, 24, 41), kBackground);
  // The rest of the image as it was (grey → BGR).
  EXPECT_EQ(px(out, 30, 10), kBackground);
  EXPECT_EQ(px(out, 0, 47), kBackground);
  // The strip: white, with the colour bar's ends.
  EXPECT_EQ(px(out, 63, 48), cv::Vec3b(255, 255, 255));
  int low = 0, high = 0;
  for (int x = 0; x < 64; ++x) {
    low += px(out, x, 48 + 30) == contribution_colour(0);
    high += px(out, x, 48 + 30) == contribution_colour(1);
  }
  EXPECT_GT(low + high, 0) << "the bar shows the map's colours";
}

TEST(ContributionPlot, ColourImagesAndGridLines) {
  Case c;
  cv::Mat colour(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  c.image = colour;
  const cv::Mat plain = plot_contributions(c.input());
  EXPECT_EQ(px(plain, 30, 10), cv::Vec3b(10, 20, 30)) << "colour stays colour";
  EXPECT_EQ(px(plain, 16, 20), cv::Vec3b(10, 20, 30));
  const cv::Mat lined = plot_contributions(c.input(/*grid_lines=*/true));
  EXPECT_GT(px(lined, 16, 20)[0], 10) << "a faint vertical line at the cell border x = 16";
  EXPECT_LT(px(lined, 16, 20)[0], 255);
  EXPECT_GT(px(lined, 30, 24)[0], 10) << "and a horizontal one at y = 24";
  EXPECT_EQ(px(lined, 30, 10), cv::Vec3b(10, 20, 30)) << "inside a cell: untouched";
  EXPECT_EQ(px(lined, 8, 6), contribution_colour(1)) << "markers over the lines";
}

TEST(ContributionPlot, NoKeptKeypointsAndBadInput) {
  Case c;
  c.kept = {0, 0, 0, 0};
  const cv::Mat out = plot_contributions(c.input());
  EXPECT_EQ(px(out, 8, 6), kDroppedColour);
  EXPECT_EQ(px(out, 9, 6), kBackground);

  c.units.pop_back();
  EXPECT_THROW(plot_contributions(c.input()), std::invalid_argument);
  Case empty;
  empty.image = cv::Mat();
  EXPECT_THROW(plot_contributions(empty.input()), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::apps
