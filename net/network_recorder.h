#pragma once
// Records a Network's passes onto an rt::Recording: the forward pass (paper §3, the PyTorch peer's layer order:
// Linear → ReLU → BatchNorm per cell, spatial pyramid max pooling, fc6/fc7 with ReLU and dropout, 40-D heads with
// ReLU, linear pose outputs), the loss, the backward pass, Adam and the contribution counts. It reads and writes
// only NetworkBuffers, through their names, for the parts' current row plan (PartBuffers::rows at recording time).
//
// Cutting a pass into segments (multi-process data-parallel training): a pass is recorded as the sequence below,
// and the points where processes must combine partial results are each reached through one call of this class,
// so a recording can be ended there and the next begun after the exchange:
//   - training forward, every per-cell layer (record_conv_forward → BatchNorm::forward_train): between the batch
//     statistics' partial-sum pass and their final pass — the partial sums (BatchNormBuffers::scratch) of every
//     process's parts are what is summed; bn_total() would become the whole global batch's cells;
//   - backward, every per-cell layer (record_conv_backward → BatchNorm::backward): likewise between its partial
//     sums (of dγ, dβ terms) and its final pass;
//   - between record_backward and record_update (record(), TrainStep): ParameterBuffers::grads is summed.
// BatchNorm records both halves of each in one call today; splitting that call is the change those cuts need.
#include <cstdint>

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

namespace sppnet::net {

class NetworkRecorder {
 public:
  // Keeps references to all three: they must outlive the recorder.
  NetworkRecorder(rt::Context& ctx, const NetworkOptions& options, const ParameterLayout& layout,
                  const NetworkBuffers& buffers);

  // Appends the whole of `pass` (not finished: the caller finishes the recording).
  void record(rt::Recording& rec, NetworkPass pass);

  // The pieces of the passes (each appends dispatches and the barriers between them).
  void record_forward(rt::Recording& rec, bool train);  // train: batch statistics, dropout, loss
  void record_backward(rt::Recording& rec);             // after record_forward(rec, true)
  void record_update(rt::Recording& rec);               // Adam on every parameter
  void record_contributions(rt::Recording& rec);        // after a forward pass

 private:
  // One per-cell convolution over every part: linear + ReLU, then batch norm (fused into the GEMM's epilogue for
  // `fused` inference).
  void record_conv_forward(rt::Recording& rec, size_t branch, uint32_t depth, bool train, bool fused);
  // fc6 … the pose outputs, then the loss when training.
  void record_head_forward(rt::Recording& rec, bool train);
  void record_head_backward(rt::Recording& rec);
  // One per-cell convolution's backward over every part: batch norm (and the ReLU before it) from d_bn_out into
  // d_linear_out, then the linear layer's dW and db and, above depth 0, ∂L/∂(its input) back into d_bn_out.
  void record_conv_backward(rt::Recording& rec, size_t branch, uint32_t depth);
  // With `affine` (inference), the layer's batch norm is applied in the epilogue (BatchNormBuffers::inference_affine).
  void record_linear_forward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& x, const rt::Buffer& y,
                             uint32_t rows, bool relu, bool affine = false);
  // dW (+)= dyᵀ·x, db (+)= Σ dy, and dx = dy·W when dx is given.
  void record_linear_backward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& dy, const rt::Buffer& x,
                              uint32_t rows, const rt::Buffer* dx, bool accumulate_dx, bool accumulate_dw);
  // Dropout forward, or its backward (the same mask applied to the gradient), of fc6 (layer 6) or fc7 (layer 7).
  void record_dropout(rt::Recording& rec, int layer, const rt::Buffer& x, const rt::Buffer& y);
  float bn_total() const;  // rows the batch statistics cover: every cell of the batch
  SppLevelShape level_shape(const PartBuffers& p, size_t branch) const;

  const NetworkOptions& opt_;
  const ParameterLayout& layout_;
  const NetworkBuffers& buf_;
  Gemm gemm_;
  BatchNorm bn_;
  SppPool pool_;
  Elementwise ew_;
  PoseLossKernel loss_;
};

}  // namespace sppnet::net
