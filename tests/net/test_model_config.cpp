// The network's shape: the paper's Table 1 and the PyTorch peer's parameter count.
#include <gtest/gtest.h>

#include "net/model_config.h"
#include "net/spp_shapes.h"

namespace sppnet::net {
namespace {

TEST(ModelConfig, PaperNetworkHasThePeersParameterCount) {
  ModelConfig c;
  EXPECT_EQ(parameter_count(c), 3055569);  // scripts/torch_reference.py counts 3,055,569
  EXPECT_EQ(pooled_features(c), 1536);
  c.grid = 32;  // the grid changes activations, not parameters
  EXPECT_EQ(parameter_count(c), 3055569);
}

TEST(ModelConfig, LayersFollowTableOne) {
  auto layers = model_layers({});
  ASSERT_EQ(layers.size(), 12u + 6u);
  EXPECT_EQ(layers[0].name, "conv0/1");
  EXPECT_EQ(layers[0].in, 133);
  EXPECT_EQ(layers[3].out, 512);   // conv0/4
  EXPECT_EQ(layers[7].out, 128);   // conv1/4
  EXPECT_EQ(layers[11].out, 32);   // conv2/4
  EXPECT_EQ(layers[12].name, "fc6");
  EXPECT_EQ(layers[12].in, 1536);
  EXPECT_EQ(layers[12].out, 1024);
  EXPECT_FALSE(layers[16].relu);   // pose_t
  EXPECT_EQ(layers[17].out, 4);    // pose_q
}

TEST(ModelConfig, SizeVariantsScaleParametersAsThePaper) {
  // Tables 4–5: half the channels ≈ ¼ of the parameters, double ≈ 4×.
  double base = double(parameter_count({}));
  double quarter = double(parameter_count({16, 0.25, Pooling::Spp}));
  double four = double(parameter_count({16, 4.0, Pooling::Spp}));
  EXPECT_NEAR(quarter / base, 0.25, 0.03);
  EXPECT_NEAR(four / base, 4.0, 0.2);
}

TEST(ModelConfig, PoolingAblationsKeepOneBranch) {
  ModelConfig single{16, 1.0, Pooling::Single}, multi{16, 1.0, Pooling::Multi};
  EXPECT_EQ(pooled_features(single), 512);
  EXPECT_EQ(model_branches(single).size(), 1u);
  EXPECT_EQ(model_branches(single)[0].level, 0);
  EXPECT_EQ(pooled_features(multi), 512);
  EXPECT_EQ(model_branches(multi)[0].level, 2);
  EXPECT_EQ(parse_pooling("multi"), Pooling::Multi);
  EXPECT_THROW(parse_pooling("pyramid"), std::invalid_argument);
  EXPECT_THROW(model_layers({17, 1.0, Pooling::Spp}), std::invalid_argument);
}

// The finer finest level pools branch 2 into 8×8 bins: four times its features, fc6 wider by as much, nothing else.
TEST(ModelConfig, FinestLevelThreePoolsBranchTwoIntoEightByEightBins) {
  ModelConfig paper, finer;
  finer.finest_level = 3;
  EXPECT_EQ(model_branches(finer)[2].level, 3);
  EXPECT_EQ(model_branches(finer)[0].level, 0);
  EXPECT_EQ(model_branches(finer)[1].level, 1);
  EXPECT_EQ(pooled_features(finer), 512 + 4 * 128 + 64 * 32);
  EXPECT_EQ(parameter_count(finer) - parameter_count(paper), int64_t(48 * 32) * 1024);
  ModelConfig multi = finer;
  multi.pooling = Pooling::Multi;
  EXPECT_EQ(pooled_features(multi), 64 * 32);
  ModelConfig single = finer;
  single.pooling = Pooling::Single;
  EXPECT_THROW(single.validate(), std::invalid_argument);
  ModelConfig four = paper;
  four.finest_level = 4;
  EXPECT_THROW(model_layers(four), std::invalid_argument);
  four.finest_level = 1;
  EXPECT_THROW(four.validate(), std::invalid_argument);
}

TEST(SppShapes, TrainingStepProductsAreComplete) {
  // 18 layers, the three first convolutions run as one: 16 × fwd + bwd-weights, plus bwd-data for all but that
  // input layer; repeated shapes merged.
  int products = 0;
  bool grouped = false;
  for (const SppGemm& g : spp_training_gemms(16, 300)) {
    products += g.count;
    grouped |= g.layer == "conv*/1 fwd" && g.dims.n == 3 * 128 && g.dims.k == uint32_t(kInputChannels);
  }
  EXPECT_EQ(products, 16 * 2 + 15);
  EXPECT_TRUE(grouped);
}

}  // namespace
}  // namespace sppnet::net
