#pragma once
// Every device buffer of a Network, grouped by what it holds, and the one place where they are allocated and given
// defined contents (allocate_network_buffers). The batch is split into parts of whole views wherever a per-cell
// tensor would exceed maxStorageBufferRange: per-cell tensors live per part, batch-level tensors (a row per view)
// once. Names: `X_out` is layer X's output (after its ReLU where it has one), `X_dropped` that output after
// dropout, `d_Y` the gradient of the loss with respect to Y. Row strides are the layers' padded ld_in / ld_out.
#include <cstdint>
#include <memory>
#include <vector>

#include "net/batchnorm.h"
#include "net/network_options.h"
#include "net/parameters.h"
#include "runtime/buffer.h"
#include "runtime/context.h"

namespace sppnet::net {

// Buffers shaped like the flat parameter buffer: every tensor at its ParameterLayout offset.
struct ParameterBuffers {
  rt::Buffer params;
  rt::Buffer grads;          // written by the backward pass (dW, db, dγ, dβ, ds), read by Adam
  rt::Buffer adam_m, adam_v;  // Adam's moments
};

// Batch-norm state of the per-cell layers: ParameterLayout::stat_floats entries each, layer l's at l.stat.
struct BatchNormBuffers {
  rt::Buffer batch_mean, batch_invstd;   // this batch's statistics: written by the training forward, read backward
  rt::Buffer running_mean, running_var;  // what inference normalises with; updated by the training forward
  rt::Buffer scratch;                    // partial sums of 256-row chunks of every part (BatchNorm's passes)
  rt::Buffer inference_affine;           // fused inference: a scale per entry, then a shift per entry
  rt::Buffer inference_affine_table;     // the (γ, β) offsets of every entry (infer_affine_table)
};

// One convolution's per-cell outputs in one part: rows × ld_out.
struct ConvActivations {
  rt::Buffer relu_out;  // ReLU(linear): what its batch norm normalises (unused by fused inference)
  rt::Buffer bn_out;    // the batch-norm output: the next convolution's input, or what the branch pools
};

// Columns [col, col + the layer's width) of a rows × ld map: what one convolution reads or writes (a branch's share
// of the grouped first convolutions, or a whole map).
struct MapColumns {
  const rt::Buffer& map;
  uint32_t col = 0;
  uint32_t ld = 0;  // 0: the row length of the layer that reads or writes it (its ld_in or ld_out)
};

// One part of the batch: consecutive whole views and every per-cell tensor of them.
struct PartBuffers {
  uint32_t first_view = 0, views = 0;
  uint32_t cells = 0;     // views · G²
  uint32_t capacity = 0;  // rows allocated (every cell, plus the shared empty row when skipping)
  uint32_t rows = 0;      // rows the uploaded batch computes (its row plan)
  uint32_t first_ld = 0;  // row length of `first`: ParameterLayout::first_layers().ld_out
  rt::Buffer input;       // rows × Network::kInputStride, compacted when skipping empty cells
  ConvActivations first;  // every branch's first convolution side by side (ParameterLayout::first_layers)
  std::vector<std::vector<ConvActivations>> convs;  // [branch][depth − 1], depth ≥ 1; read through conv()
  // The backward pass of a branch, convolution by convolution from the top, rows × the widest layer:
  // d_bn_out holds ∂L/∂(the layer's batch-norm output), batch-norm backward writes ∂L/∂(its linear output, before
  // the ReLU) into d_linear_out, and the linear backward writes ∂L/∂(its input) — the batch-norm output of the
  // convolution below — back into d_bn_out.
  // The grouped first convolutions' ∂L/∂(batch-norm output) gathers every branch's share before their one
  // backward pass: rows × first_ld.
  rt::Buffer d_bn_out, d_linear_out, d_first_bn_out;
  std::vector<rt::Buffer> pool_argmax;  // per branch: the winning row of every max-pool unit
  rt::Buffer contributions;             // cells int32: max-pool units each cell wins
  // Only when skipping empty cells (null otherwise): the row each cell reads (int32), the cells each row stands for.
  std::unique_ptr<rt::Buffer> cell_row, row_weight;

  // Convolution `depth` ≥ 1 of branch `branch`, as ParameterLayout::conv_layer counts them (depth 0 is `first`).
  const ConvActivations& conv(size_t branch, uint32_t depth) const { return convs.at(branch).at(depth - 1); }
  // What convolution `depth` reads: the part's input at depth 0 (the grouped first convolutions), the batch-norm
  // output of the one below above it, at depth 1 branch `branch`'s columns of the grouped first convolutions'
  // (`first_column`: ParameterLayout::first_layer_column).
  MapColumns conv_input(size_t branch, uint32_t depth, uint32_t first_column) const {
    if (depth == 0) return {input, 0, 0};
    if (depth == 1) return {first.bn_out, first_column, first_ld};
    return {conv(branch, depth - 1).bn_out, 0, 0};
  }
};

// Batch-level tensors of the forward pass, batch rows each.
struct BatchActivations {
  rt::Buffer features;              // fc6's input: every branch's pooled level side by side
  rt::Buffer fc6_out, fc6_dropped;  // dropped: training only
  rt::Buffer fc7_out, fc7_dropped;
  rt::Buffer fc8_t_out, fc8_q_out;  // the two 40-D heads
  rt::Buffer pose_t, pose_q;        // the outputs: t (x y z, padded to 4), q (w x y z, unnormalised)
};

// Their gradients. The backward pass takes each ReLU in place: after it, d_X_out holds ∂L/∂(X's linear output).
struct BatchGradients {
  rt::Buffer d_features;
  rt::Buffer d_fc6_out, d_fc6_dropped;
  rt::Buffer d_fc7_out, d_fc7_dropped;
  rt::Buffer d_fc8_t_out, d_fc8_q_out;
  rt::Buffer d_pose_t, d_pose_q;
};

// The loss's inputs and result.
struct LossBuffers {
  rt::Buffer t_target, q_target;  // batch × 4: the uploaded ground truth (t padded to 4)
  rt::Buffer values;              // loss, mean translation term, mean rotation term
};

struct NetworkBuffers {
  ParameterBuffers parameters;
  BatchNormBuffers batch_norm;
  std::vector<PartBuffers> parts;
  BatchActivations activations;
  BatchGradients gradients;
  LossBuffers loss;
  rt::Buffer step_state;  // the StepState of the next replay
  rt::Buffer ones;        // rows × 4 ones, as many rows as a part or the batch: the 1ᵀ of the bias gradients

  // Where layer `l`'s batch norm reads and writes (a per-cell layer).
  BatchNormLayer batch_norm_layer(const LayerParams& l) const;
};

// Every buffer for `options` (parts sized to the device's maxStorageBufferRange), with defined contents: zeros
// (padding columns are read by the GEMMs), running variance and `ones` 1, and, when skipping empty cells, every part
// holding an all-empty batch (its zeroed cell rows point at the zero row 0) until a batch is uploaded. Parameters
// and the step state are left for the Network to upload. Throws std::length_error when one view does not fit.
NetworkBuffers allocate_network_buffers(rt::Context& ctx, const NetworkOptions& options, const ParameterLayout& layout);

}  // namespace sppnet::net
