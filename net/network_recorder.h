#pragma once
// Records a Network's passes onto an rt::RecordingChain: the forward pass (paper §3, the PyTorch peer's layer order:
// Linear → ReLU → BatchNorm per cell, spatial pyramid max pooling, fc6/fc7 with ReLU and dropout, 40-D heads with
// ReLU, linear pose outputs), the loss, the backward pass, Adam and the contribution counts. It reads and writes
// only NetworkBuffers, through their names, for the parts' current row plan (PartBuffers::rows at recording time).
//
// Data-parallel training (NetworkOptions::ranks of several ranks) cuts the training passes where the ranks
// exchange sums (the chain's host steps, net/distributed/step_exchange.h); a network of its own records each pass
// as one command buffer, exactly as before:
//   - training forward, every per-cell layer (record_conv_forward): between BatchNorm::local_moments and
//     apply_moments — every rank's per-channel moments are combined; bn_total() is the global batch's cells;
//   - backward, every per-cell layer (record_conv_backward): between BatchNorm::gradient_sums and
//     apply_gradients — dβ, dγ are summed;
//   - after the backward pass (before Adam): every gradient and the loss values are summed; after the forward
//     pass of TrainLoss: the loss values.
// Dropout masks are indexed by the view's place in the global batch (NetworkOptions::first_view), and the loss is
// this rank's share of the global batch's (LossShare), so the sums are the one-process values.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "net/adam.h"
#include "net/batchnorm.h"
#include "net/elementwise.h"
#include "net/gemm.h"
#include "net/network_buffers.h"
#include "net/network_options.h"
#include "net/parameters.h"
#include "net/pose_loss.h"
#include "net/spp_pool.h"
#include "runtime/context.h"
#include "runtime/recording.h"
#include "runtime/recording_chain.h"
#include "net/distributed/step_exchange.h"

namespace sppnet::net {

class NetworkRecorder {
 public:
  // Keeps references to all three: they must outlive the recorder. The buffers are not const: the host steps of a
  // data-parallel pass write the exchanged sums into them.
  NetworkRecorder(rt::Context& ctx, const NetworkOptions& options, const ParameterLayout& layout,
                  NetworkBuffers& buffers);

  // Appends the whole of `pass` (not finished: the caller finishes the chain).
  void record(rt::RecordingChain& chain, NetworkPass pass);
  // Seconds the host steps of data-parallel passes spent since the last call.
  double take_exchange_seconds() { return exchange_ ? exchange_->take_seconds() : 0.0; }

  // The pieces of the passes (each appends dispatches and the barriers between them).
  void record_forward(rt::RecordingChain& chain, bool train);  // train: batch statistics, dropout, loss
  void record_backward(rt::RecordingChain& chain);             // after record_forward(chain, true)
  void record_update(rt::Recording& rec);                      // Adam on every parameter
  void record_contributions(rt::Recording& rec);               // after a forward pass

 private:
  // One per-cell convolution over every part: linear + ReLU, then batch norm (fused into the GEMM's epilogue for
  // `fused` inference). Depth 0 is every branch's first convolution at once (ParameterLayout::first_layers; `branch`
  // is not read), one product over the shared input instead of one per branch.
  void record_conv_forward(rt::RecordingChain& chain, size_t branch, uint32_t depth, bool train, bool fused);
  // fc6 … the pose outputs, then the loss when training.
  void record_head_forward(rt::Recording& rec, bool train);
  void record_head_backward(rt::Recording& rec);
  // fc6 or fc7 (`layer` 6 or 7) backward from ∂L/∂(its dropped output): through dropout and the ReLU into d_out,
  // then the linear layer's dW, db and ∂L/∂(its input) into d_input.
  void record_fc_backward(rt::Recording& rec, int layer, const rt::Buffer& d_dropped, const rt::Buffer& out,
                          const rt::Buffer& d_out, const rt::Buffer& input, const rt::Buffer& d_input);
  // One per-cell convolution's backward over every part: batch norm (and the ReLU before it) from d_bn_out into
  // d_linear_out, then the linear layer's dW and db and, above depth 0, ∂L/∂(its input) back into d_bn_out (at
  // depth 1 into the branch's columns of d_first_bn_out). Depth 0 as in record_conv_forward, once every branch
  // has written its columns of d_first_bn_out.
  void record_conv_backward(rt::RecordingChain& chain, size_t branch, uint32_t depth);
  // Convolution `depth` of `branch` (depth 0: the grouped first convolutions), its activations in part `p` and what
  // it reads there.
  const LayerParams& conv_params(size_t branch, uint32_t depth) const;
  const ConvActivations& conv_activations(const PartBuffers& p, size_t branch, uint32_t depth) const;
  MapColumns conv_input(const PartBuffers& p, size_t branch, uint32_t depth) const;
  // With `affine` (inference), the layer's batch norm is applied in the epilogue (BatchNormBuffers::inference_affine).
  // A map's ld 0 is the layer's own (ld_in for x, ld_out for y).
  void record_linear_forward(rt::Recording& rec, const LayerParams& l, MapColumns x, const rt::Buffer& y,
                             uint32_t rows, bool relu, bool affine = false);
  // dW (+)= dyᵀ·x, db (+)= Σ dy unless the batch norm above computed it (bias_gradient false), and dx = dy·W
  // when dx is given.
  void record_linear_backward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& dy, MapColumns x,
                              uint32_t rows, std::optional<MapColumns> dx, bool accumulate_dx, bool accumulate_dw,
                              bool bias_gradient = true);
  // Dropout forward, or its backward (the same mask applied to the gradient), of fc6 (layer 6) or fc7 (layer 7).
  void record_dropout(rt::Recording& rec, int layer, const rt::Buffer& x, const rt::Buffer& y);
  float bn_total() const;  // rows the batch statistics cover: every cell of the (global) batch
  SppLevelShape level_shape(const PartBuffers& p, size_t branch) const;

  const NetworkOptions& opt_;
  const ParameterLayout& layout_;
  const LayerParams first_layers_;  // layout_.first_layers()
  NetworkBuffers& buf_;
  Gemm gemm_;
  BatchNorm bn_;
  SppPool pool_;
  Elementwise ew_;
  Adam adam_;
  PoseLossKernel loss_;
  // Data-parallel only: the exchanges, one batch norm's moments at a time, and the dβ, dγ ranges of every batch
  // norm (whole-batch sums before the gradients are summed).
  std::unique_ptr<distributed::StepExchange> exchange_;
  std::unique_ptr<rt::Buffer> moments_;
  std::vector<distributed::FloatRange> bn_gradient_ranges_;
};

}  // namespace sppnet::net
