// The detector's scale window: the 0.5th to 99.5th percentile of the training keypoints' known scales.
#include <gtest/gtest.h>

#include "synth/synthesis/scale_window.h"

namespace sppnet::test {
namespace {

TEST(ScaleWindow, IsTheTrainingKeypointsOwnRange) {
  synth::Map map;
  map.views.resize(2);
  // 1 000 keypoints of scales 0.8, 0.81, … and some of unknown scale (0), which do not count.
  for (int i = 0; i < 1000; ++i) {
    synth::Keypoint k;
    k.scale = 0.8 + 0.01 * i;
    map.views[i % 2].keypoints.push_back(k);
    map.views[0].keypoints.push_back(synth::Keypoint{});
  }
  const auto w = synth::detector_scale_window(map);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->first, 0.8 + 0.01 * 5, 1e-12);
  EXPECT_NEAR(w->second, 0.8 + 0.01 * 995, 1e-12);
}

TEST(ScaleWindow, NoneWithoutScales) {
  synth::Map map;
  map.views.resize(1);
  map.views[0].keypoints.resize(3);
  EXPECT_FALSE(synth::detector_scale_window(map).has_value());
}

}  // namespace
}  // namespace sppnet::test
