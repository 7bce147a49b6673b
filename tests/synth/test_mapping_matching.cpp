// Descriptor matching: the exact nearest neighbours cv::BFMatcher (NORM_L2) finds, Lowe's ratio test and the
// mutual check, on descriptors whose true correspondences are known.
#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>

#include "tests/support/mapping_fixture.h"
#include "synth/sfm/feature_matching.h"

namespace sppnet::test {
namespace {

using synth::mapping::FeatureMatch;

std::vector<synth::Keypoint> keypoints_with(const std::vector<std::array<uint8_t, 128>>& descriptors) {
  std::vector<synth::Keypoint> out(descriptors.size());
  for (std::size_t i = 0; i < descriptors.size(); ++i) out[i].descriptor = descriptors[i];
  return out;
}

cv::Mat as_cv(const std::vector<synth::Keypoint>& kps) {
  cv::Mat m(static_cast<int>(kps.size()), 128, CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    for (int d = 0; d < 128; ++d) m.at<float>(i, d) = kps[i].descriptor[d];
  }
  return m;
}

std::vector<FeatureMatch> match(const std::vector<synth::Keypoint>& a, const std::vector<synth::Keypoint>& b,
                                synth::mapping::MatchingOptions options = {}) {
  return synth::mapping::match_descriptors(synth::mapping::prepare_descriptors(a),
                                           synth::mapping::prepare_descriptors(b), options);
}

TEST(MappingMatching, RecoversAPermutationOfNoisyCopies) {
  std::mt19937 rng(1);
  std::vector<std::array<uint8_t, 128>> da, db;
  for (int i = 0; i < 700; ++i) da.push_back(random_descriptor(rng));
  std::vector<uint32_t> perm(da.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  db.resize(da.size());
  for (std::size_t i = 0; i < da.size(); ++i) db[perm[i]] = perturbed(da[i], 4, rng);
  for (int i = 0; i < 300; ++i) db.push_back(random_descriptor(rng));  // clutter with no partner
  const std::vector<FeatureMatch> m = match(keypoints_with(da), keypoints_with(db));
  ASSERT_EQ(m.size(), da.size());
  for (const FeatureMatch& f : m) EXPECT_EQ(f.b, perm[f.a]);
  EXPECT_TRUE(std::is_sorted(m.begin(), m.end(), [](auto& x, auto& y) { return x.a < y.a; }));
}

TEST(MappingMatching, TheRatioTestDropsAmbiguousMatchesAndTheMutualCheckDropsShared) {
  std::mt19937 rng(2);
  const auto base = random_descriptor(rng), other = random_descriptor(rng), third = random_descriptor(rng);
  // Two near-copies of `base` in b: its best match is not distinctive.
  const auto a = keypoints_with({base});
  const auto b = keypoints_with({perturbed(base, 1, rng), perturbed(base, 1, rng), other});
  EXPECT_TRUE(match(a, b).empty());
  synth::mapping::MatchingOptions loose;
  loose.ratio = 1.01;
  EXPECT_EQ(match(a, b, loose).size(), 1u);

  // Two keypoints of a both nearest to one of b: only the nearer is mutual.
  const auto a2 = keypoints_with({perturbed(third, 2, rng), perturbed(third, 8, rng)});
  const auto b2 = keypoints_with({third, other});
  EXPECT_EQ(match(a2, b2), (std::vector<FeatureMatch>{{0, 0}}));
  synth::mapping::MatchingOptions one_way;
  one_way.mutual = false;
  EXPECT_EQ(match(a2, b2, one_way), (std::vector<FeatureMatch>{{0, 0}, {1, 0}}));

  // A single candidate cannot pass a ratio test; nothing to match is no error.
  EXPECT_TRUE(match(a, keypoints_with({base})).empty());
  EXPECT_TRUE(match({}, b).empty());
}

TEST(MappingMatching, SameMatchesAsOpenCvBruteForce) {
  std::mt19937 rng(3);
  std::vector<std::array<uint8_t, 128>> da, db;
  // Half the descriptors of b are noisy copies of a's, so many pass the ratio test and many do not.
  for (int i = 0; i < 600; ++i) da.push_back(random_descriptor(rng));
  for (int i = 0; i < 600; ++i) db.push_back(i % 2 ? random_descriptor(rng) : perturbed(da[(i * 7) % 600], 40, rng));
  const auto a = keypoints_with(da), b = keypoints_with(db);

  cv::BFMatcher bf(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward, backward;
  bf.knnMatch(as_cv(a), as_cv(b), forward, 2);
  bf.knnMatch(as_cv(b), as_cv(a), backward, 1);
  std::vector<FeatureMatch> expected;
  for (const auto& f : forward) {
    if (f.size() == 2 && f[0].distance < 0.8f * f[1].distance && backward[f[0].trainIdx][0].trainIdx == f[0].queryIdx) {
      expected.push_back({static_cast<uint32_t>(f[0].queryIdx), static_cast<uint32_t>(f[0].trainIdx)});
    }
  }
  const std::vector<FeatureMatch> got = match(a, b);
  EXPECT_GT(expected.size(), 50u);
  EXPECT_LT(expected.size(), 290u);  // the ratio test drops some true ones
  EXPECT_EQ(got, expected);
}

}  // namespace
}  // namespace sppnet::test
