#include "net/network_recorder.h"

#include <algorithm>
#include <string>
#include <vector>

#include "net/distributed/communicator.h"
#include "net/hash.h"

namespace sppnet::net {

NetworkRecorder::NetworkRecorder(rt::Context& ctx, const NetworkOptions& options, const ParameterLayout& layout,
                                 NetworkBuffers& buffers)
    : opt_(options), layout_(layout), first_layers_(layout.first_layers()), buf_(buffers), gemm_(ctx), bn_(ctx),
      pool_(ctx), ew_(ctx), adam_(ctx), loss_(ctx) {
  if (!opt_.ranks || opt_.ranks->size() < 2) return;
  exchange_ = std::make_unique<distributed::StepExchange>(*opt_.ranks);
  uint32_t widest = 0;
  for (const LayerParams& l : layout_.layers) {
    if (!l.shape.per_cell) continue;
    const BatchNormLayer b = buf_.batch_norm_layer(l);
    widest = std::max(widest, b.stride());
    bn_gradient_ranges_.push_back({b.dbeta_off, b.ch});
    bn_gradient_ranges_.push_back({b.dgamma_off, b.ch});
  }
  moments_ = std::make_unique<rt::Buffer>(ctx, 3 * size_t(widest) * 4, "bn moments");
}

void NetworkRecorder::record(rt::RecordingChain& chain, NetworkPass pass) {
  const bool train = pass == NetworkPass::TrainLoss || pass == NetworkPass::TrainGradients ||
                     pass == NetworkPass::TrainStep;
  record_forward(chain, train);
  if (pass == NetworkPass::TrainLoss && exchange_)
    chain.cut([this] { exchange_->sum_loss(buf_.loss.values); });
  if (pass == NetworkPass::TrainGradients || pass == NetworkPass::TrainStep) {
    record_backward(chain);
    if (exchange_)
      chain.cut([this] {
        exchange_->sum_gradients(buf_.parameters.grads, layout_.floats, bn_gradient_ranges_, buf_.loss.values);
      });
  }
  if (pass == NetworkPass::TrainStep) record_update(chain.current());
  if (pass == NetworkPass::InferWithContributions) record_contributions(chain.current());
}

float NetworkRecorder::bn_total() const {
  const uint32_t views = opt_.global_batch ? opt_.global_batch : opt_.batch;
  return float(uint64_t(views) * uint32_t(opt_.config.grid * opt_.config.grid));
}

SppLevelShape NetworkRecorder::level_shape(const PartBuffers& p, size_t branch) const {
  const LayerParams& last = layout_.conv_layer(branch, kConvsPerBranch - 1);
  return {.batch = p.views,
          .grid = uint32_t(opt_.config.grid),
          .ch = uint32_t(last.shape.out),
          .ld = last.ld_out,
          .level = uint32_t(layout_.branches[branch].level),
          .y_ld = layout_.layer("fc6").ld_in,
          .y_off = layout_.feature_column(branch),
          .view_base = p.first_view,
          .map_rows = p.rows,
          .mean = opt_.config.bin_pooling == BinPooling::Mean};
}

void NetworkRecorder::record_linear_forward(rt::Recording& rec, const LayerParams& l, MapColumns x,
                                            const rt::Buffer& y, uint32_t rows, bool relu, bool affine) {
  const rt::Buffer& params = buf_.parameters.params;
  GemmDims d;
  d.m = rows, d.n = uint32_t(l.shape.out), d.k = uint32_t(l.shape.in);
  d.lda = x.ld ? x.ld : l.ld_in, d.ldb = l.ld_in, d.ldc = l.ld_out;
  d.a_off = x.col, d.b_off = l.weight, d.bias_off = l.bias;
  d.scale_off = l.stat, d.shift_off = layout_.stat_floats + l.stat;
  gemm_.record(rec, GemmOp::NT, d, x.map, params, y, &params, {true, false, relu, affine}, l.shape.name + " fwd",
               affine ? &buf_.batch_norm.inference_affine : nullptr);
}

void NetworkRecorder::record_linear_backward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& dy,
                                             MapColumns x, uint32_t rows, std::optional<MapColumns> dx,
                                             bool accumulate_dx, bool accumulate_dw, bool bias_gradient) {
  const rt::Buffer &params = buf_.parameters.params, &grads = buf_.parameters.grads;
  const uint32_t in = uint32_t(l.shape.in), out = uint32_t(l.shape.out);
  GemmDims dw;  // dW (out × in) = dyᵀ · x
  dw.m = out, dw.n = in, dw.k = rows;
  dw.lda = l.ld_out, dw.ldb = x.ld ? x.ld : l.ld_in, dw.ldc = l.ld_in, dw.b_off = x.col, dw.c_off = l.weight;
  gemm_.record(rec, GemmOp::TN, dw, dy, x.map, grads, nullptr, {false, accumulate_dw, false}, l.shape.name + " dW");
  if (bias_gradient) {
    GemmDims db;  // db (1 × out) = 1ᵀ · dy
    db.m = 1, db.n = out, db.k = rows;
    db.lda = 4, db.ldb = l.ld_out, db.ldc = l.ld_out, db.c_off = l.bias;
    gemm_.record(rec, GemmOp::TN, db, buf_.ones, dy, grads, nullptr, {false, accumulate_dw, false},
                 l.shape.name + " db");
  }
  if (dx) {
    GemmDims dd;  // dx (rows × in) = dy · W
    dd.m = rows, dd.n = in, dd.k = out;
    dd.lda = l.ld_out, dd.ldb = l.ld_in, dd.ldc = dx->ld ? dx->ld : l.ld_in, dd.b_off = l.weight, dd.c_off = dx->col;
    gemm_.record(rec, GemmOp::NN, dd, dy, params, dx->map, nullptr, {false, accumulate_dx, false},
                 l.shape.name + " dx");
  }
}

void NetworkRecorder::record_dropout(rt::Recording& rec, int layer, const rt::Buffer& x, const rt::Buffer& y) {
  const LayerParams& l = layout_.layer("fc" + std::to_string(layer));
  ew_.dropout(rec, opt_.batch * l.ld_out, x, y, buf_.step_state, dropout_layer_seed(opt_.seed, uint32_t(layer)),
              opt_.dropout, opt_.first_view * l.ld_out);  // the mask of these views' place in the global batch
}

const LayerParams& NetworkRecorder::conv_params(size_t branch, uint32_t depth) const {
  return depth == 0 ? first_layers_ : layout_.conv_layer(branch, depth);
}

const ConvActivations& NetworkRecorder::conv_activations(const PartBuffers& p, size_t branch, uint32_t depth) const {
  return depth == 0 ? p.first : p.conv(branch, depth);
}

MapColumns NetworkRecorder::conv_input(const PartBuffers& p, size_t branch, uint32_t depth) const {
  return p.conv_input(branch, depth, depth == 0 ? 0 : layout_.first_layer_column(branch));
}

void NetworkRecorder::record_conv_forward(rt::RecordingChain& chain, size_t branch, uint32_t depth, bool train,
                                          bool fused) {
  const LayerParams& l = conv_params(branch, depth);
  rt::Recording& rec = chain.current();
  if (fused) {  // linear → ReLU → batch norm in one pass, straight into the batch-norm output
    for (const PartBuffers& p : buf_.parts)
      record_linear_forward(rec, l, conv_input(p, branch, depth), conv_activations(p, branch, depth).bn_out, p.rows,
                            true, true);
    rec.barrier();
    return;
  }
  for (const PartBuffers& p : buf_.parts)
    record_linear_forward(rec, l, conv_input(p, branch, depth), conv_activations(p, branch, depth).relu_out, p.rows,
                          true);
  rec.barrier();
  std::vector<BatchNormPart> bn_parts;
  for (const PartBuffers& p : buf_.parts) {
    const ConvActivations& a = conv_activations(p, branch, depth);
    bn_parts.push_back({p.rows, &a.relu_out, &a.bn_out, nullptr, nullptr, p.row_weight.get()});
  }
  const BatchNormLayer layer = buf_.batch_norm_layer(l);
  if (train && exchange_) {  // the statistics of every rank's rows
    bn_.local_moments(rec, layer, bn_parts, buf_.batch_norm.scratch, *moments_);
    chain.cut([this, layer] { exchange_->combine_moments(*moments_, layer.ch, layer.stride()); });
    bn_.apply_moments(chain.current(), layer, bn_parts, *moments_, bn_total());
  } else if (train) {
    bn_.forward_train(rec, layer, bn_parts, buf_.batch_norm.scratch, bn_total());
  } else {
    bn_.forward_infer(rec, layer, bn_parts);
  }
  chain.current().barrier();
}

void NetworkRecorder::record_forward(rt::RecordingChain& chain, bool train) {
  rt::Recording& rec = chain.current();  // until the first cut: the affine map
  const bool fused = !train && opt_.fuse_inference_batchnorm;
  const BatchNormBuffers& bn = buf_.batch_norm;
  if (fused) {  // every per-cell batch norm as scale and shift, for the GEMM epilogues below
    bn_.infer_affine(rec, buf_.parameters.params, bn.running_mean, bn.running_var, bn.inference_affine_table,
                     layout_.stat_floats, BatchNormLayer{}.eps, bn.inference_affine, layout_.stat_floats);
    rec.barrier();
  }
  record_conv_forward(chain, 0, 0, train, fused);  // every branch's first convolution
  for (size_t k = 0; k < layout_.branches.size(); ++k) {
    for (uint32_t depth = 1; depth < uint32_t(kConvsPerBranch); ++depth)
      record_conv_forward(chain, k, depth, train, fused);
    for (const PartBuffers& p : buf_.parts)
      pool_.forward(chain.current(), level_shape(p, k), p.conv(k, kConvsPerBranch - 1).bn_out,
                    buf_.activations.features, p.pool_argmax[k], p.cell_row.get());
  }
  chain.current().barrier();
  record_head_forward(chain.current(), train);
}

void NetworkRecorder::record_head_forward(rt::Recording& rec, bool train) {
  const BatchActivations& a = buf_.activations;
  const uint32_t B = opt_.batch;
  record_linear_forward(rec, layout_.layer("fc6"), {a.features}, a.fc6_out, B, true);
  rec.barrier();
  if (train) {
    record_dropout(rec, 6, a.fc6_out, a.fc6_dropped);
    rec.barrier();
  }
  record_linear_forward(rec, layout_.layer("fc7"), {train ? a.fc6_dropped : a.fc6_out}, a.fc7_out, B, true);
  rec.barrier();
  if (train) {
    record_dropout(rec, 7, a.fc7_out, a.fc7_dropped);
    rec.barrier();
  }
  const rt::Buffer& fc8_in = train ? a.fc7_dropped : a.fc7_out;
  record_linear_forward(rec, layout_.layer("fc8_t"), {fc8_in}, a.fc8_t_out, B, true);
  record_linear_forward(rec, layout_.layer("fc8_q"), {fc8_in}, a.fc8_q_out, B, true);
  rec.barrier();
  record_linear_forward(rec, layout_.layer("pose_t"), {a.fc8_t_out}, a.pose_t, B, false);
  record_linear_forward(rec, layout_.layer("pose_q"), {a.fc8_q_out}, a.pose_q, B, false);
  rec.barrier();
  if (train) {
    const BatchGradients& g = buf_.gradients;
    const LossBuffers& loss = buf_.loss;
    const PoseLossBuffers lb{&a.pose_t,         &a.pose_q,          &loss.t_target,  &loss.q_target,
                             &buf_.parameters.params, &g.d_pose_t, &g.d_pose_q, &buf_.parameters.grads,
                             &loss.values,      layout_.log_vars,   layout_.log_vars};
    // This rank's share of the global batch's loss: rank 0 adds the constant terms.
    const LossShare share{opt_.global_batch, !opt_.ranks || opt_.ranks->rank() == 0};
    loss_.record(rec, B, lb, opt_.norm, share);
    rec.barrier();
  }
}

void NetworkRecorder::record_backward(rt::RecordingChain& chain) {
  record_head_backward(chain.current());
  for (size_t k = 0; k < layout_.branches.size(); ++k) {
    rt::Recording& rec = chain.current();
    for (const PartBuffers& p : buf_.parts)
      pool_.backward(rec, level_shape(p, k), buf_.gradients.d_features, p.pool_argmax[k], p.d_bn_out,
                     p.cell_row.get());
    rec.barrier();
    for (uint32_t depth = kConvsPerBranch - 1; depth >= 1; --depth) record_conv_backward(chain, k, depth);
  }
  record_conv_backward(chain, 0, 0);  // every branch's first convolution, from all their columns of d_first_bn_out
}

void NetworkRecorder::record_head_backward(rt::Recording& rec) {
  const BatchActivations& a = buf_.activations;
  const BatchGradients& g = buf_.gradients;
  const uint32_t B = opt_.batch;
  record_linear_backward(rec, layout_.layer("pose_t"), g.d_pose_t, {a.fc8_t_out}, B, MapColumns{g.d_fc8_t_out},
                         false, false);
  record_linear_backward(rec, layout_.layer("pose_q"), g.d_pose_q, {a.fc8_q_out}, B, MapColumns{g.d_fc8_q_out},
                         false, false);
  rec.barrier();
  ew_.relu_backward(rec, B * layout_.layer("fc8_t").ld_out, a.fc8_t_out, g.d_fc8_t_out, g.d_fc8_t_out);
  ew_.relu_backward(rec, B * layout_.layer("fc8_q").ld_out, a.fc8_q_out, g.d_fc8_q_out, g.d_fc8_q_out);
  rec.barrier();
  record_linear_backward(rec, layout_.layer("fc8_t"), g.d_fc8_t_out, {a.fc7_dropped}, B,
                         MapColumns{g.d_fc7_dropped}, false, false);
  rec.barrier();  // both heads write d_fc7_dropped: the second accumulates
  record_linear_backward(rec, layout_.layer("fc8_q"), g.d_fc8_q_out, {a.fc7_dropped}, B,
                         MapColumns{g.d_fc7_dropped}, true, false);
  rec.barrier();
  record_fc_backward(rec, 7, g.d_fc7_dropped, a.fc7_out, g.d_fc7_out, a.fc6_dropped, g.d_fc6_dropped);
  record_fc_backward(rec, 6, g.d_fc6_dropped, a.fc6_out, g.d_fc6_out, a.features, g.d_features);
}

void NetworkRecorder::record_fc_backward(rt::Recording& rec, int layer, const rt::Buffer& d_dropped,
                                         const rt::Buffer& out, const rt::Buffer& d_out, const rt::Buffer& input,
                                         const rt::Buffer& d_input) {
  const LayerParams& l = layout_.layer("fc" + std::to_string(layer));
  record_dropout(rec, layer, d_dropped, d_out);
  rec.barrier();
  ew_.relu_backward(rec, opt_.batch * l.ld_out, out, d_out, d_out);
  rec.barrier();
  record_linear_backward(rec, l, d_out, {input}, opt_.batch, MapColumns{d_input}, false, false);
  rec.barrier();
}

void NetworkRecorder::record_conv_backward(rt::RecordingChain& chain, size_t branch, uint32_t depth) {
  const LayerParams& l = conv_params(branch, depth);
  std::vector<BatchNormPart> bn_parts;
  for (const PartBuffers& p : buf_.parts)
    bn_parts.push_back({p.rows, &conv_activations(p, branch, depth).relu_out, nullptr,
                        depth == 0 ? &p.d_first_bn_out : &p.d_bn_out, &p.d_linear_out, p.row_weight.get()});
  // relu_mask: relu_out is a ReLU's output, so d_linear_out is taken through it. The pass that writes d_linear_out
  // also sums it over the rows into the linear layer's bias gradient (cheaper than a product over every cell).
  const BatchNormLayer layer = buf_.batch_norm_layer(l);
  const BatchNorm::BiasGradient bias{l.bias, &buf_.batch_norm.scratch};
  if (exchange_) {  // dβ, dγ over every rank's rows
    bn_.gradient_sums(chain.current(), layer, bn_parts, buf_.batch_norm.scratch);
    chain.cut([this, layer] {
      exchange_->sum_ranges(buf_.parameters.grads, {{layer.dbeta_off, layer.ch}, {layer.dgamma_off, layer.ch}});
    });
    bn_.apply_gradients(chain.current(), layer, bn_parts, bn_total(), /*relu_mask=*/true, bias);
  } else {
    bn_.backward(chain.current(), layer, bn_parts, buf_.batch_norm.scratch, bn_total(), /*relu_mask=*/true, bias);
  }
  rt::Recording& rec = chain.current();
  rec.barrier();
  for (size_t pi = 0; pi < buf_.parts.size(); ++pi) {
    const PartBuffers& p = buf_.parts[pi];
    const MapColumns dx = depth == 1 ? MapColumns{p.d_first_bn_out, layout_.first_layer_column(branch), p.first_ld}
                                     : MapColumns{p.d_bn_out, 0, 0};
    record_linear_backward(rec, l, p.d_linear_out, conv_input(p, branch, depth), p.rows,
                           depth == 0 ? std::optional<MapColumns>() : dx, false, pi > 0, /*bias_gradient=*/false);
    rec.barrier();  // the next part accumulates into the same dW, db
  }
}

void NetworkRecorder::record_update(rt::Recording& rec) {
  const ParameterBuffers& w = buf_.parameters;
  adam_.step(rec, layout_.floats, w.params, w.grads, w.adam_m, w.adam_v, buf_.step_state, opt_.adam);
  rec.barrier();
}

void NetworkRecorder::record_contributions(rt::Recording& rec) {
  for (const PartBuffers& p : buf_.parts) {
    rec.fill(p.contributions, 0);
    for (size_t k = 0; k < layout_.branches.size(); ++k)
      pool_.contributions(rec, level_shape(p, k), p.pool_argmax[k], p.contributions);
  }
  rec.barrier();
}

}  // namespace sppnet::net
