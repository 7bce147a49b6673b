// Descriptor standardisation (net/descriptor_standardisation.h): the statistics are each channel's mean and
// deviation of d/255 over every keypoint, a channel without spread is centred but not blown up, and applying them
// rewrites only the descriptor channels of filled cells (empty cells stay the all-zero row).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "net/descriptor_standardisation.h"
#include "net/grid_encoder.h"

namespace sppnet::test {
namespace {

synth::Keypoint keypoint(double x, double y, uint8_t first, uint8_t rest) {
  synth::Keypoint k;
  k.x = x, k.y = y, k.scale = 2, k.orientation = 0.5;
  k.descriptor.fill(rest);
  k.descriptor[0] = first;
  return k;
}

TEST(DescriptorStandardisation, FitsEachChannelsMeanAndDeviationOverAllKeypoints) {
  std::vector<synth::View> views(2);
  views[0].keypoints = {keypoint(1, 1, 0, 51), keypoint(5, 5, 102, 51)};
  views[1].keypoints = {keypoint(9, 9, 51, 51)};
  const net::DescriptorStandardisation s = net::fit_descriptor_standardisation(views);
  ASSERT_EQ(s.mean.size(), 128u);
  ASSERT_EQ(s.std.size(), 128u);
  EXPECT_NEAR(s.mean[0], 0.2, 1e-6);                       // (0 + 0.4 + 0.2) / 3
  EXPECT_NEAR(s.std[0], std::sqrt(0.08 / 3), 1e-6);        // population deviation
  EXPECT_NEAR(s.mean[1], 0.2, 1e-6);
  EXPECT_FLOAT_EQ(s.std[1], float(1.0 / 255));            // no spread: one descriptor step
  EXPECT_NO_THROW(s.validate());
  EXPECT_TRUE(s.enabled());
}

TEST(DescriptorStandardisation, RewritesOnlyTheDescriptorsOfFilledCells) {
  std::vector<synth::View> views(1);
  views[0].keypoints = {keypoint(1, 1, 0, 51), keypoint(30, 30, 102, 51)};
  const net::DescriptorStandardisation s = net::fit_descriptor_standardisation(views);
  const net::GridEncoding plain = net::encode_grid(views[0].keypoints, 32, 32, 16, 1);
  net::GridEncoding e = plain;
  s.apply(e.cells.data(), e.keypoint.data(), e.keypoint.size());
  for (size_t cell = 0; cell < e.keypoint.size(); ++cell) {
    for (uint32_t c = 0; c < e.ld; ++c) {
      const float was = plain.cells[cell * e.ld + c], now = e.cells[cell * e.ld + c];
      if (e.keypoint[cell] >= 0 && c < 128)
        EXPECT_NEAR(now, (was - s.mean[c]) / s.std[c], 1e-5) << "cell " << cell << " channel " << c;
      else
        EXPECT_EQ(now, was) << "cell " << cell << " channel " << c;
    }
  }
  EXPECT_EQ(e.filled, 2u);
  // The two descriptors' first channels (0 and 0.4) land one deviation either side of their mean.
  const size_t a = 0 * 16 + 0, b = 15 * 16 + 15;
  EXPECT_NEAR(e.cells[a * e.ld], -1.0, 1e-5);
  EXPECT_NEAR(e.cells[b * e.ld], 1.0, 1e-5);
}

TEST(DescriptorStandardisation, OffChangesNothing) {
  std::vector<synth::View> views(1);
  views[0].keypoints = {keypoint(1, 1, 7, 9)};
  const net::GridEncoding plain = net::encode_grid(views[0].keypoints, 32, 32, 16, 1);
  net::GridEncoding e = plain;
  net::DescriptorStandardisation{}.apply(e.cells.data(), e.keypoint.data(), e.keypoint.size());
  EXPECT_EQ(e.cells, plain.cells);
  EXPECT_EQ(net::describe_standardisation({}), "off");
}

TEST(DescriptorStandardisation, RefusesNoKeypointsAndBadStatistics) {
  EXPECT_THROW(net::fit_descriptor_standardisation(std::vector<synth::View>(3)), std::invalid_argument);
  net::DescriptorStandardisation s;
  s.mean.assign(127, 0.f);
  s.std.assign(128, 1.f);
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.mean.assign(128, 0.f);
  EXPECT_NO_THROW(s.validate());
  s.std[3] = -1.f;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.std[3] = 1.f;
  s.mean[9] = std::nanf("");
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test
