// ParameterLayout's named views of the model: a branch's convolutions and its columns among the pooled features, the
// branches' first convolutions as one layer, and the move to and from the checkpoints' layer-by-layer order.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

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

// The branches' first convolutions are one wider layer: their weights row after row (padding rows included, so the
// rows continue the product's columns), then their biases, γ, β and statistics each end to end. Width 0.02 gives
// them 18 channels each, padded to 20.
TEST(ParameterLayout, FirstConvolutionsSitSideBySideAsOneLayer) {
  const ParameterLayout spp(ModelConfig{16, 0.02, Pooling::Spp});
  const LayerParams g = spp.first_layers();
  const LayerParams& first = spp.conv_layer(0, 0);
  ASSERT_EQ(first.shape.out, 18);
  EXPECT_EQ(g.shape.out, 60);
  EXPECT_EQ(g.ld_out, 60u);
  EXPECT_EQ(g.ld_in, first.ld_in);
  for (size_t k = 0; k < spp.branches.size(); ++k) {
    const LayerParams& l = spp.conv_layer(k, 0);
    const uint32_t col = spp.first_layer_column(k);
    EXPECT_EQ(col, 20 * k);
    EXPECT_EQ(l.weight, g.weight + col * g.ld_in) << k;
    EXPECT_EQ(l.bias, g.bias + col) << k;
    EXPECT_EQ(l.gamma, g.gamma + col) << k;
    EXPECT_EQ(l.beta, g.beta + col) << k;
    EXPECT_EQ(l.stat, g.stat + col) << k;
  }
  // The initial padding rows are zero and their γ too, so the padding channels stay zero through training.
  const std::vector<float> w = initial_parameters(spp, 3);
  for (uint32_t i = 0; i < 2 * g.ld_in; ++i) EXPECT_EQ(w[g.weight + 18 * g.ld_in + i], 0.f) << i;
  EXPECT_EQ(w[g.gamma + 18], 0.f);
  EXPECT_EQ(w[g.gamma + 17], 1.f);
  EXPECT_THROW(spp.first_layer_column(3), std::out_of_range);
  EXPECT_THROW(ParameterLayout(ModelConfig{16, 0.02, Pooling::Spp}, LayoutOrder::LayerByLayer).first_layers(),
               std::logic_error);
}

// Moving every tensor to the layer-by-layer order (the checkpoint files') and back gives every value back, padding
// aside; one model's first convolution sits elsewhere in each order.
TEST(ParameterLayout, RelayoutMovesEveryTensorBetweenTheOrders) {
  const ModelConfig c{16, 0.02, Pooling::Spp};
  const ParameterLayout grouped(c), by_layer(c, LayoutOrder::LayerByLayer);
  EXPECT_NE(grouped.layer("conv1/1").weight, by_layer.layer("conv1/1").weight);
  EXPECT_EQ(by_layer.layer("conv0/2").weight, by_layer.layer("conv0/1").beta + 20);  // layer by layer
  const std::vector<float> w = initial_parameters(grouped, 9);
  const std::vector<float> file = relayout_parameters(w, grouped, by_layer);
  ASSERT_EQ(file.size(), by_layer.floats);
  for (const std::string name : {"conv1/1", "conv2/4", "fc6", "pose_q"}) {
    const LayerParams &a = grouped.layer(name), &b = by_layer.layer(name);
    for (uint32_t i = 0; i < uint32_t(a.shape.out) * a.ld_in; ++i) ASSERT_EQ(file[b.weight + i], w[a.weight + i]);
    for (uint32_t i = 0; i < a.ld_out; ++i) ASSERT_EQ(file[b.bias + i], w[a.bias + i]);
  }
  EXPECT_EQ(relayout_parameters(file, by_layer, grouped), w);
  std::vector<float> stats(grouped.stat_floats);
  for (size_t i = 0; i < stats.size(); ++i) stats[i] = float(i);
  EXPECT_EQ(relayout_statistics(relayout_statistics(stats, grouped, by_layer), by_layer, grouped), stats);
  EXPECT_EQ(relayout_statistics(stats, grouped, by_layer)[by_layer.layer("conv1/1").stat + 3],
            stats[grouped.layer("conv1/1").stat + 3]);
  EXPECT_THROW(relayout_parameters(w, grouped, ParameterLayout(ModelConfig{16, 0.25, Pooling::Spp})),
               std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::net
