#include "net/reference/network_reference.h"

#include <stdexcept>
#include <string>

#include "net/grid_encoder.h"
#include "net/reference/batchnorm.h"
#include "net/reference/dropout.h"
#include "net/reference/gemm.h"
#include "net/reference/relu.h"
#include "net/reference/spp_pool.h"

namespace sppnet::net::reference {
namespace {

using Vec = std::vector<double>;

// y (rows × out, tight) = x (rows × in, tight) · Wᵀ + b, then ReLU when asked; W and b read from the flat parameters.
Vec linear_forward(const LayerParams& l, const Vec& x, uint32_t rows, std::span<const double> w, bool relu) {
  const uint32_t in = uint32_t(l.shape.in), out = uint32_t(l.shape.out);
  GemmDims d;
  d.m = rows, d.n = out, d.k = in;
  d.lda = in, d.ldb = l.ld_in, d.ldc = out;
  d.b_off = l.weight, d.bias_off = l.bias;
  Vec y(size_t(rows) * out);
  gemm<double>(GemmOp::NT, d, x.data(), w.data(), y.data(), w.data(), {true, false, relu});
  return y;
}

// dW = dyᵀ·x and db = Σ dy written at the layer's offsets of the flat gradients; dx = dy·W when dx is given.
void linear_backward(const LayerParams& l, const Vec& dy, const Vec& x, uint32_t rows, std::span<const double> w,
                     Vec& grads, Vec* dx) {
  const uint32_t in = uint32_t(l.shape.in), out = uint32_t(l.shape.out);
  GemmDims dw;
  dw.m = out, dw.n = in, dw.k = rows;
  dw.lda = out, dw.ldb = in, dw.ldc = l.ld_in, dw.c_off = l.weight;
  gemm<double>(GemmOp::TN, dw, dy.data(), x.data(), grads.data(), nullptr, {});
  for (uint32_t o = 0; o < out; ++o) {
    double sum = 0;
    for (uint32_t r = 0; r < rows; ++r) sum += dy[size_t(r) * out + o];
    grads[l.bias + o] = sum;
  }
  if (!dx) return;
  GemmDims dd;
  dd.m = rows, dd.n = in, dd.k = out;
  dd.lda = out, dd.ldb = l.ld_in, dd.ldc = in, dd.b_off = l.weight;
  dx->assign(size_t(rows) * in, 0.0);
  gemm<double>(GemmOp::NN, dd, dy.data(), w.data(), dx->data(), nullptr, {});
}

// Inverted dropout in place on a rows × ch tensor, with the device's mask: the kernel indexes the padded rows
// (row · ld + channel), so the reference does too. The backward pass applies the same function to the gradient.
void apply_dropout(Vec& h, uint32_t rows, uint32_t ch, uint32_t ld, uint32_t seed, uint32_t step, float p) {
  if (p == 0.f) return;
  const double scale = 1.0 / (1.0 - double(p));
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < ch; ++c) {
      double& v = h[size_t(r) * ch + c];
      v = dropout_keep(seed, step, r * ld + c, p) ? v * scale : 0.0;
    }
}

Vec relu_backward_of(const Vec& y, const Vec& dy) {
  Vec dx(y.size());
  relu_backward(y.size(), y.data(), dy.data(), dx.data());
  return dx;
}

// What one branch's backward pass needs from its forward pass.
struct BranchTape {
  const BranchShape* shape = nullptr;
  std::vector<const LayerParams*> layers;  // its four 1×1 layers
  std::vector<Vec> relu_out, bn_out, mean, invstd;
  std::vector<int32_t> argmax;
  uint32_t column = 0;  // first column of its pooled features in the fc6 input
};

void require_size(size_t got, size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("network reference: ") + what + " has " + std::to_string(got) +
                                " values, expected " + std::to_string(want));
}

}  // namespace

NetworkReferenceResult network_reference(const NetworkReferenceSettings& s, std::span<const double> w,
                                         std::span<const float> cells, std::span<const float> t_gt,
                                         std::span<const float> q_gt, bool gradients) {
  const ParameterLayout L(s.config);
  const uint32_t B = s.batch, G = uint32_t(s.config.grid), rows = B * G * G;
  const bool mean = s.config.bin_pooling == BinPooling::Mean;
  if (B == 0) throw std::invalid_argument("network reference: batch must be at least 1 view");
  require_size(w.size(), L.floats, "the parameters");
  require_size(cells.size(), size_t(rows) * kEncodedLd, "the cells");
  require_size(t_gt.size(), size_t(B) * 3, "t_gt");
  require_size(q_gt.size(), size_t(B) * 4, "q_gt");
  // PyTorch's BatchNorm1d default (the device holds it as the float nearest, BatchNormLayer::eps).
  const double eps = 1e-5;

  Vec x0(size_t(rows) * kInputChannels);
  for (uint32_t r = 0; r < rows; ++r)
    for (int c = 0; c < kInputChannels; ++c) x0[size_t(r) * kInputChannels + c] = cells[size_t(r) * kEncodedLd + c];

  // The three branches: Linear → ReLU → BatchNorm (batch statistics over every cell) four times, then one level of
  // the pyramid into its columns of the fc6 input.
  const std::vector<BranchShape> branches = model_branches(s.config);
  const LayerParams &fc6 = L.layer("fc6"), &fc7 = L.layer("fc7"), &fc8_t = L.layer("fc8_t"),
                    &fc8_q = L.layer("fc8_q"), &pose_t = L.layer("pose_t"), &pose_q = L.layer("pose_q");
  const uint32_t F = uint32_t(fc6.shape.in);
  Vec features(size_t(B) * F, 0.0);
  std::vector<BranchTape> tapes(branches.size());
  uint32_t column = 0;
  for (size_t k = 0; k < branches.size(); ++k) {
    BranchTape& tape = tapes[k];
    tape.shape = &branches[k];
    tape.column = column;
    for (int d = 0; d < 4; ++d) {
      const Vec& x = d == 0 ? x0 : tape.bn_out[d - 1];
      const LayerParams& l = L.layer("conv" + std::to_string(branches[k].index) + "/" + std::to_string(d + 1));
      const uint32_t ch = uint32_t(l.shape.out);
      tape.layers.push_back(&l);
      tape.relu_out.push_back(linear_forward(l, x, rows, w, true));
      tape.bn_out.emplace_back(size_t(rows) * ch);
      tape.mean.emplace_back(ch);
      tape.invstd.emplace_back(ch);
      batchnorm_forward_train<double>(rows, ch, tape.relu_out.back().data(), w.data() + l.gamma, w.data() + l.beta,
                                      eps, tape.bn_out.back().data(), tape.mean.back().data(),
                                      tape.invstd.back().data());
    }
    const uint32_t ch = uint32_t(branches[k].channels), width = (1u << (2 * branches[k].level)) * ch;
    Vec pooled(size_t(B) * width);
    tape.argmax.resize(pooled.size());
    spp_pool_forward<double>(B, G, ch, branches[k].level, tape.bn_out[3].data(), pooled.data(), tape.argmax.data(),
                             nullptr, mean);
    for (uint32_t v = 0; v < B; ++v)
      for (uint32_t j = 0; j < width; ++j) features[size_t(v) * F + column + j] = pooled[size_t(v) * width + j];
    column += width;
  }

  // fc6, fc7 (ReLU, dropout), the 40-D heads (ReLU) and the linear pose outputs.
  const uint32_t seed6 = dropout_layer_seed(s.seed, 6), seed7 = dropout_layer_seed(s.seed, 7);
  const Vec h6 = linear_forward(fc6, features, B, w, true);
  Vec d6 = h6;
  apply_dropout(d6, B, uint32_t(fc6.shape.out), fc6.ld_out, seed6, s.step, s.dropout);
  const Vec h7 = linear_forward(fc7, d6, B, w, true);
  Vec d7 = h7;
  apply_dropout(d7, B, uint32_t(fc7.shape.out), fc7.ld_out, seed7, s.step, s.dropout);
  const Vec ht = linear_forward(fc8_t, d7, B, w, true), hq = linear_forward(fc8_q, d7, B, w, true);
  NetworkReferenceResult out;
  out.t = linear_forward(pose_t, ht, B, w, false);
  out.q = linear_forward(pose_q, hq, B, w, false);

  const Vec tg(t_gt.begin(), t_gt.end()), qg(q_gt.begin(), q_gt.end());
  Vec dt(size_t(B) * 3), dq(size_t(B) * 4);
  double ds_t = 0, ds_q = 0;
  const PoseLoss pl = pose_loss<double>(B, out.t.data(), out.q.data(), tg.data(), qg.data(), w[L.log_vars],
                                        w[L.log_vars + 1], s.norm, dt.data(), dq.data(), &ds_t, &ds_q);
  out.loss = pl.loss, out.t_term = pl.t_term, out.q_term = pl.q_term;
  if (!gradients) return out;

  Vec& g = out.gradients;
  g.assign(L.floats, 0.0);
  g[L.log_vars] = ds_t;
  g[L.log_vars + 1] = ds_q;
  Vec dht, dhq, dd7_t, dd7_q, dd6, d_features;
  linear_backward(pose_t, dt, ht, B, w, g, &dht);
  linear_backward(pose_q, dq, hq, B, w, g, &dhq);
  linear_backward(fc8_t, relu_backward_of(ht, dht), d7, B, w, g, &dd7_t);
  linear_backward(fc8_q, relu_backward_of(hq, dhq), d7, B, w, g, &dd7_q);
  Vec dh7 = dd7_t;  // both heads read d7
  for (size_t i = 0; i < dh7.size(); ++i) dh7[i] += dd7_q[i];
  apply_dropout(dh7, B, uint32_t(fc7.shape.out), fc7.ld_out, seed7, s.step, s.dropout);
  linear_backward(fc7, relu_backward_of(h7, dh7), d6, B, w, g, &dd6);
  apply_dropout(dd6, B, uint32_t(fc6.shape.out), fc6.ld_out, seed6, s.step, s.dropout);
  linear_backward(fc6, relu_backward_of(h6, dd6), features, B, w, g, &d_features);

  for (BranchTape& tape : tapes) {
    const uint32_t ch = uint32_t(tape.shape->channels), width = (1u << (2 * tape.shape->level)) * ch;
    Vec d_pooled(size_t(B) * width);
    for (uint32_t v = 0; v < B; ++v)
      for (uint32_t j = 0; j < width; ++j) d_pooled[size_t(v) * width + j] = d_features[size_t(v) * F + tape.column + j];
    Vec dy(size_t(rows) * ch);
    spp_pool_backward<double>(B, G, ch, tape.shape->level, d_pooled.data(), tape.argmax.data(), dy.data(), nullptr,
                              0, mean);
    for (int d = 3; d >= 0; --d) {
      const LayerParams& l = *tape.layers[d];
      const uint32_t c = uint32_t(l.shape.out);
      Vec d_relu_out(size_t(rows) * c);
      batchnorm_backward<double>(rows, c, tape.relu_out[d].data(), w.data() + l.gamma, tape.mean[d].data(),
                                 tape.invstd[d].data(), dy.data(), d_relu_out.data(), g.data() + l.gamma,
                                 g.data() + l.beta);
      const Vec dz = relu_backward_of(tape.relu_out[d], d_relu_out);
      linear_backward(l, dz, d == 0 ? x0 : tape.bn_out[d - 1], rows, w, g, d == 0 ? nullptr : &dy);
    }
  }
  return out;
}

}  // namespace sppnet::net::reference
