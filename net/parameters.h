#pragma once
// Where every learnable tensor of an SPP-Net lives in the model's one flat parameter buffer (and, at the same
// offsets, in the gradient and Adam-moment buffers), so one Adam dispatch updates them all and a checkpoint is one
// array. Weights are stored out × in with rows padded to a multiple of 4 floats (the GEMM kernels' alignment);
// padding is zero and stays zero (its gradient is zero). Batch-norm running statistics live apart (not learned).
//
// Every branch's first convolution reads the same input, so their tensors sit side by side (weights row after row,
// then the biases, γ, β and statistics each end to end): together they are one wider layer (first_layers()), which
// the network runs as one product instead of one per branch. Checkpoint files keep every tensor layer by layer
// (LayoutOrder::LayerByLayer, the order of every file version); relayout_parameters() and relayout_statistics()
// move the arrays between the two orders.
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

enum class LayoutOrder { FirstLayersGrouped, LayerByLayer };

struct ParameterLayout {
  std::vector<LayerParams> layers;    // in model_layers() order
  std::vector<BranchShape> branches;  // in model_branches() order
  uint32_t log_vars = 0;            // s_T, s_q
  uint32_t floats = 0;              // size of the flat buffer, padding included
  uint32_t stat_floats = 0;         // size of each batch-norm statistics buffer

  LayoutOrder order = LayoutOrder::FirstLayersGrouped;
  explicit ParameterLayout(const ModelConfig& c, LayoutOrder order = LayoutOrder::FirstLayersGrouped);
  const LayerParams& layer(const std::string& name) const;  // throws std::out_of_range
  // Convolution `depth` (0 … kConvsPerBranch − 1, named "conv<index>/<depth + 1>") of branches[branch]: `branch`
  // counts the model's branches, it is not BranchShape::index (a single-level model has only branch 0). Throws
  // std::out_of_range.
  const LayerParams& conv_layer(size_t branch, uint32_t depth) const;
  // The first column of branches[branch]'s pooled level among the pooled features (fc6's input).
  uint32_t feature_column(size_t branch) const;
  // Every branch's first convolution as one layer (FirstLayersGrouped only): out is the sum of their ld_out, the
  // padding columns between them included (zero weights, zero γ: they stay zero), named "conv*/1".
  LayerParams first_layers() const;
  // Whether layers[i] is one of the branches' first convolutions (model_layers(): the convolutions branch by branch).
  bool is_first_layer(size_t i) const { return i % kConvsPerBranch == 0 && i / kConvsPerBranch < branches.size(); }
  // The first output column of branches[branch]'s first convolution within first_layers().
  uint32_t first_layer_column(size_t branch) const;
};

// Every tensor of `params` (laid out by `from`) at its place in `to`, the same model's other order; and the same for
// the batch-norm statistics arrays.
std::vector<float> relayout_parameters(const std::vector<float>& params, const ParameterLayout& from,
                                       const ParameterLayout& to);
std::vector<float> relayout_statistics(const std::vector<float>& stats, const ParameterLayout& from,
                                       const ParameterLayout& to);

// PyTorch's default initialisation, from `seed`: Linear W, b ~ U(−1/√in, 1/√in); γ = 1, β = 0; s_T = 0, s_q = −3
// (paper: initial s_T = 0, s_q = −3). Padding is zero.
std::vector<float> initial_parameters(const ParameterLayout& layout, uint64_t seed);

inline uint32_t round_up4(uint32_t v) { return (v + 3) / 4 * 4; }

}  // namespace sppnet::net
