#pragma once
// Where every learnable tensor of an SPP-Net lives in the model's one flat parameter buffer (and, at the same
// offsets, in the gradient and Adam-moment buffers), so one Adam dispatch updates them all and a checkpoint is one
// array. Weights are stored out × in with rows padded to a multiple of 4 floats (the GEMM kernels' alignment);
// padding is zero and stays zero (its gradient is zero). Batch-norm running statistics live apart (not learned).
#include <cstdint>
#include <string>
#include <vector>

#include "net/model_config.h"

namespace sppnet::net {

struct LayerParams {
  LayerShape shape;
  uint32_t ld_in = 0;          // padded row length of the weight (and of the layer's input rows)
  uint32_t ld_out = 0;         // padded row length of the layer's output rows
  uint32_t weight = 0;         // offset of W (out × ld_in)
  uint32_t bias = 0;           // offset of b (out)
  uint32_t gamma = 0, beta = 0;  // batch-norm γ, β (per-cell layers only)
  uint32_t stat = 0;           // offset into the batch-norm statistics buffers (per-cell layers only)
};

struct ParameterLayout {
  std::vector<LayerParams> layers;    // in model_layers() order
  std::vector<BranchShape> branches;  // in model_branches() order
  uint32_t log_vars = 0;            // s_T, s_q
  uint32_t floats = 0;              // size of the flat buffer, padding included
  uint32_t stat_floats = 0;         // size of each batch-norm statistics buffer

  explicit ParameterLayout(const ModelConfig& c);
  const LayerParams& layer(const std::string& name) const;  // throws std::out_of_range
  // Convolution `depth` (0 … kConvsPerBranch − 1, named "conv<index>/<depth + 1>") of branches[branch]: `branch`
  // counts the model's branches, it is not BranchShape::index (a single-level model has only branch 0). Throws
  // std::out_of_range.
  const LayerParams& conv_layer(size_t branch, uint32_t depth) const;
  // The first column of branches[branch]'s pooled level among the pooled features (fc6's input).
  uint32_t feature_column(size_t branch) const;
};

// PyTorch's default initialisation, from `seed`: Linear W, b ~ U(−1/√in, 1/√in); γ = 1, β = 0; s_T = 0, s_q = −3
// (paper: initial s_T = 0, s_q = −3). Padding is zero.
std::vector<float> initial_parameters(const ParameterLayout& layout, uint64_t seed);

inline uint32_t round_up4(uint32_t v) { return (v + 3) / 4 * 4; }

}  // namespace sppnet::net
