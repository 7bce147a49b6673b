// Synthetic views at given poses (synth/synthesis/views_at_poses.h): what `eval --views synthetic-test` predicts.
#include <gtest/gtest.h>

#include "synth/synthesis/pose_augmentation.h"
#include "synth/synthesis/views_at_poses.h"
#include "tests/synth/synthesis_fixture.h"

namespace sppnet::synth {
namespace {

View test_view(const std::string& name, const Pose& pose) {
  View v;
  v.name = name;
  v.intrinsics = test::test_camera();
  v.pose = pose;
  v.test = true;
  return v;
}

TEST(SynthesisAtPoses, EachKeptViewHasThePoseAndNameAskedForAndPrunedOnesAreListed) {
  const Map map = test::corridor();
  SynthesisOptions o;
  o.threads = 1;
  o.occlusion.enabled = false;
  // Between training cameras 1 and 2, then one at the near wall (z = 3, 0.7 m in front of it: near the cloud).
  const std::vector<View> at = {test_view("test/a", test::camera_at({0.6, 0.1, 0.2}, 4)),
                                test_view("test/near", test::camera_at({1.5, 0, 2.3})),
                                test_view("test/b", test::camera_at({1.9, -0.1, -0.3}, -6))};
  const ViewsAtPoses got = synthesize_at_poses(map, at, o);
  ASSERT_EQ(got.views.size(), 2u);
  ASSERT_EQ(got.rejected, std::vector<std::size_t>{1});
  for (int k = 0; k < 2; ++k) {
    const View& v = got.views[k];
    const View& want = at[k == 0 ? 0 : 2];
    EXPECT_EQ(v.name, want.name);
    EXPECT_TRUE(v.test && v.synthetic && !v.train);
    EXPECT_EQ(v.intrinsics, want.intrinsics);
    EXPECT_TRUE(v.pose.c.isApprox(want.pose.c));
    EXPECT_NEAR(v.pose.q.angularDistance(want.pose.q), 0.0, 1e-12);
    EXPECT_GT(v.keypoints.size(), 50u);
    // Each keypoint is labelled with its kind: the counts add up, projected map points first.
    ASSERT_EQ(got.kind_counts.size(), got.views.size());
    const auto& kinds = got.kind_counts[k];
    EXPECT_EQ(std::size_t(kinds[0]) + kinds[1] + kinds[2] + kinds[3], v.keypoints.size());
    EXPECT_GT(kinds[0], 0u);
    for (const Keypoint& kp : v.keypoints) {  // realism on: pixel noise, outliers, copied descriptors and scales
      EXPECT_GE(kp.x, 0);
      EXPECT_LE(kp.x, v.intrinsics.width);
      EXPECT_GT(kp.scale, 0);
    }
  }
  // A pose's view does not depend on the other poses asked for, and is the same on every call.
  const ViewsAtPoses alone = synthesize_at_poses(map, {at[2]}, o);
  ASSERT_EQ(alone.views.size(), 1u);
  EXPECT_EQ(alone.views[0], got.views[1]);
  EXPECT_EQ(synthesize_at_poses(map, at, o).views, got.views);
}

TEST(SynthesisAtPoses, AMapWithoutTrainingViewsIsRefused) {
  Map map = test::corridor();
  map.views.clear();
  EXPECT_THROW(synthesize_at_poses(map, {test_view("t", test::camera_at({0, 0, 0}))}, SynthesisOptions{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::synth
