// ParameterLayout's named views of the model: a branch's convolutions and its columns among the pooled features.
#include <gtest/gtest.h>

#include <stdexcept>

#include "net/parameters.h"

namespace sppnet::net {
namespace {

TEST(ParameterLayout, ConvLayerCountsTheModelsBranchesNotTheirIndex) {
  const ParameterLayout spp(ModelConfig{16, 1.0, Pooling::Spp});
  ASSERT_EQ(spp.branches.size(), 3u);
  EXPECT_EQ(spp.conv_layer(0, 0).shape.name, "conv0/1");
  EXPECT_EQ(spp.conv_layer(1, 3).shape.name, "conv1/4");
  EXPECT_EQ(spp.conv_layer(2, 2).shape.name, "conv2/3");
  EXPECT_EQ(spp.conv_layer(2, 2).weight, spp.layer("conv2/3").weight);
  EXPECT_THROW(spp.conv_layer(3, 0), std::out_of_range);
  EXPECT_THROW(spp.conv_layer(0, kConvsPerBranch), std::out_of_range);

  // Pyramid level 2 alone: its only branch is the model's branch 0, whatever BranchShape::index says.
  const ParameterLayout multi(ModelConfig{16, 1.0, Pooling::Multi});
  ASSERT_EQ(multi.branches.size(), 1u);
  EXPECT_EQ(multi.branches[0].index, 2);
  EXPECT_EQ(multi.conv_layer(0, 3).shape.name, "conv2/4");
  EXPECT_THROW(multi.conv_layer(1, 0), std::out_of_range);
}

TEST(ParameterLayout, FeatureColumnsTileFc6sInput) {
  const ParameterLayout spp(ModelConfig{16, 0.25, Pooling::Spp});
  uint32_t expected = 0;
  for (size_t k = 0; k < spp.branches.size(); ++k) {
    EXPECT_EQ(spp.feature_column(k), expected) << "branch " << k;
    const BranchShape& b = spp.branches[k];
    expected += (1u << (2 * b.level)) * uint32_t(b.channels);
  }
  EXPECT_EQ(expected, uint32_t(spp.layer("fc6").shape.in));
  EXPECT_EQ(spp.feature_column(1), uint32_t(spp.branches[0].channels));  // level 0: one bin
  EXPECT_THROW(spp.feature_column(3), std::out_of_range);
}

}  // namespace
}  // namespace sppnet::net
