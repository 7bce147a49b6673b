#include "net/network.h"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>

#include "net/reference/dropout.h"

namespace sppnet::net {

struct Network::Part {
  uint32_t first_view = 0, views = 0;
  uint32_t cells = 0;     // views · G²
  uint32_t capacity = 0;  // rows allocated (every cell, plus the shared empty row when skipping)
  uint32_t rows = 0;      // rows the uploaded batch computes (its row plan)
  std::unique_ptr<rt::Buffer> x;                      // rows × kInputStride
  std::vector<std::unique_ptr<rt::Buffer>> a, y;      // per per-cell layer: ReLU output, batch-norm output
  std::unique_ptr<rt::Buffer> g0, g1;                 // gradient ping-pong, rows × widest layer
  std::vector<std::unique_ptr<rt::Buffer>> argmax;    // per branch: winners of its pyramid level
  std::unique_ptr<rt::Buffer> contributions;          // cells int32: units won per cell
  std::unique_ptr<rt::Buffer> cell_row, weight;       // skipping empty cells: row of each cell, weight of each row
};

struct Network::CachedRecording {
  Pass pass;
  std::vector<uint32_t> plan;
  uint64_t last_use = 0;
  std::unique_ptr<rt::Recording> rec;
};

namespace {

std::unique_ptr<rt::Buffer> make(rt::Context& ctx, uint64_t floats, const std::string& name) {
  return std::make_unique<rt::Buffer>(ctx, std::max<uint64_t>(floats, 4) * 4, name);
}

uint32_t layer_seed(uint64_t seed, uint32_t layer) {
  return reference::hash32(uint32_t(seed) ^ reference::hash32(uint32_t(seed >> 32) + layer));
}

}  // namespace

Network::Network(rt::Context& ctx, const NetworkOptions& options)
    : ctx_(ctx), opt_(options), layout_(options.config), gemm_(ctx), bn_(ctx), pool_(ctx), ew_(ctx), loss_(ctx) {
  if (opt_.batch == 0) throw std::invalid_argument("network: batch must be at least 1 view");
  if (!(opt_.dropout >= 0.f && opt_.dropout < 1.f)) throw std::invalid_argument("network: dropout must be in [0, 1)");
  allocate();
  upload_parameters(initial_parameters(layout_, opt_.seed));
  set_step(1, 1e-3f);
}

Network::~Network() = default;

void Network::allocate() {
  const uint32_t cells = cells_per_view(), batch = opt_.batch;
  uint32_t widest = kInputStride;
  for (const LayerParams& l : layout_.layers)
    if (l.shape.per_cell) widest = std::max(widest, l.ld_out);
  const uint64_t view_bytes = uint64_t(cells) * widest * 4;
  uint32_t per_part = uint32_t(std::min<uint64_t>(batch, ctx_.info().max_storage_buffer_range / view_bytes));
  if (opt_.max_part_views) per_part = std::min(per_part, opt_.max_part_views);
  auto part_rows = [&](uint32_t views) { return opt_.skip_empty_cells ? row_capacity(views * cells) : views * cells; };
  while (per_part > 0 && uint64_t(part_rows(per_part)) * widest * 4 > ctx_.info().max_storage_buffer_range) --per_part;
  if (per_part == 0) throw std::length_error("network: one view's activations exceed maxStorageBufferRange");

  const auto branches = model_branches(opt_.config);
  for (uint32_t first = 0; first < batch; first += per_part) {
    auto p = std::make_unique<Part>();
    p->first_view = first;
    p->views = std::min(per_part, batch - first);
    p->cells = p->views * cells;
    p->capacity = part_rows(p->views);
    p->rows = p->capacity;
    const uint64_t rows = p->capacity;
    p->x = make(ctx_, rows * kInputStride, "input");
    for (const LayerParams& l : layout_.layers) {
      if (!l.shape.per_cell) continue;
      p->a.push_back(make(ctx_, rows * l.ld_out, l.shape.name + " relu"));
      p->y.push_back(make(ctx_, rows * l.ld_out, l.shape.name + " bn"));
    }
    p->g0 = make(ctx_, rows * widest, "grad0");
    p->g1 = make(ctx_, rows * widest, "grad1");
    p->contributions = make(ctx_, p->cells, "contributions");
    if (opt_.skip_empty_cells) {
      p->cell_row = make(ctx_, p->cells, "cell rows");
      p->weight = make(ctx_, rows, "row weights");
    }
    for (const BranchShape& b : branches)  // views · bins · channels winners
      p->argmax.push_back(make(ctx_, uint64_t(p->views) * (1u << (2 * b.level)) * b.channels, "argmax"));
    parts_.push_back(std::move(p));
  }

  const uint32_t P = layout_.floats;
  params_ = make(ctx_, P, "parameters");
  grads_ = make(ctx_, P, "gradients");
  adam_m_ = make(ctx_, P, "adam m");
  adam_v_ = make(ctx_, P, "adam v");
  bn_mean_ = make(ctx_, layout_.stat_floats, "bn mean");
  bn_invstd_ = make(ctx_, layout_.stat_floats, "bn invstd");
  run_mean_ = make(ctx_, layout_.stat_floats, "bn running mean");
  run_var_ = make(ctx_, layout_.stat_floats, "bn running var");
  uint64_t chunks = 0;
  for (auto& p : parts_) chunks += (p->capacity + 255) / 256;
  bn_scratch_ = make(ctx_, 3 * chunks * widest, "bn scratch");
  bn_affine_ = make(ctx_, 2 * uint64_t(layout_.stat_floats), "bn inference scale, shift");
  std::vector<BatchNormLayer> bn_layers;
  for (const LayerParams& l : layout_.layers)
    if (l.shape.per_cell) bn_layers.push_back(bn_layer(l));
  const std::vector<uint32_t> table = infer_affine_table(bn_layers, layout_.stat_floats);
  bn_affine_table_ = make(ctx_, table.size(), "bn inference table");
  bn_affine_table_->upload(std::span<const uint32_t>(table));
  state_ = make(ctx_, sizeof(StepState) / 4, "step state");
  uint32_t ones_rows = std::max(parts_[0]->capacity, batch);
  ones_ = make(ctx_, uint64_t(ones_rows) * 4, "ones");

  const LayerParams& fc6 = layout_.layer("fc6");
  features_ld_ = fc6.ld_in;
  auto batch_tensor = [&](const char* layer, bool output, const std::string& name) {
    const LayerParams& l = layout_.layer(layer);
    return make(ctx_, uint64_t(batch) * (output ? l.ld_out : l.ld_in), name);
  };
  features_ = batch_tensor("fc6", false, "features");
  d_features_ = batch_tensor("fc6", false, "d features");
  h6_ = batch_tensor("fc6", true, "h6");
  d6_ = batch_tensor("fc6", true, "dropout6");
  h7_ = batch_tensor("fc7", true, "h7");
  d7_ = batch_tensor("fc7", true, "dropout7");
  ht_ = batch_tensor("fc8_t", true, "ht");
  hq_ = batch_tensor("fc8_q", true, "hq");
  t_ = batch_tensor("pose_t", true, "t");
  q_ = batch_tensor("pose_q", true, "q");
  dh6_ = batch_tensor("fc6", true, "dh6");
  dd6_ = batch_tensor("fc6", true, "dd6");
  dh7_ = batch_tensor("fc7", true, "dh7");
  dd7_ = batch_tensor("fc7", true, "dd7");
  dht_ = batch_tensor("fc8_t", true, "dht");
  dhq_ = batch_tensor("fc8_q", true, "dhq");
  dt_ = batch_tensor("pose_t", true, "dt");
  dq_ = batch_tensor("pose_q", true, "dq");
  t_gt_ = make(ctx_, uint64_t(batch) * 4, "t target");
  q_gt_ = make(ctx_, uint64_t(batch) * 4, "q target");
  loss_values_ = make(ctx_, 4, "loss");

  // Defined contents everywhere: zeros (padding columns are read by the GEMMs), ones, running variance 1.
  rt::Recording init(ctx_);
  for (auto& p : parts_) {
    for (rt::Buffer* b : {p->x.get(), p->g0.get(), p->g1.get()}) init.fill(*b, 0);
    for (rt::Buffer* b : {p->cell_row.get(), p->weight.get()})
      if (b) init.fill(*b, 0);
    for (auto& b : p->a) init.fill(*b, 0);
    for (auto& b : p->y) init.fill(*b, 0);
  }
  for (rt::Buffer* b : {grads_.get(), adam_m_.get(), adam_v_.get(), bn_mean_.get(), bn_invstd_.get(), run_mean_.get(),
                        features_.get(), d_features_.get(), h6_.get(), d6_.get(), h7_.get(), d7_.get(), ht_.get(),
                        hq_.get(), t_.get(), q_.get(), dh6_.get(), dd6_.get(), dh7_.get(), dd7_.get(), dht_.get(),
                        dhq_.get(), dt_.get(), dq_.get(), t_gt_.get(), q_gt_.get(), loss_values_.get()})
    init.fill(*b, 0);
  init.fill(*run_var_, std::bit_cast<uint32_t>(1.0f));
  init.fill(*ones_, std::bit_cast<uint32_t>(1.0f));
  init.run();
  // Until a batch is uploaded, every part holds an all-empty batch: the zeroed cell rows point at the zero row 0.
  if (opt_.skip_empty_cells)
    for (auto& p : parts_) {
      p->rows = std::min(p->capacity, row_quantum(p->cells));
      const float empty = float(p->cells);
      p->weight->upload(&empty, sizeof empty);
    }
}

BatchNormLayer Network::bn_layer(const LayerParams& l) const {
  BatchNormLayer b;
  b.ch = uint32_t(l.shape.out);
  b.ld = l.ld_out;
  b.params = params_.get();
  b.gamma_off = l.gamma, b.beta_off = l.beta;
  b.grads = grads_.get();
  b.dgamma_off = l.gamma, b.dbeta_off = l.beta;
  b.mean = bn_mean_.get(), b.invstd = bn_invstd_.get();
  b.running_mean = run_mean_.get(), b.running_var = run_var_.get();
  b.stat_off = l.stat;
  return b;
}

float Network::bn_total() const { return float(uint64_t(opt_.batch) * cells_per_view()); }

SppLevelShape Network::level_shape(const Part& p, size_t branch, uint32_t column) const {
  const BranchShape br = model_branches(opt_.config)[branch];
  const LayerParams& last = layout_.layers[4 * branch + 3];
  return {p.views,      uint32_t(opt_.config.grid), uint32_t(last.shape.out), last.ld_out, uint32_t(br.level), features_ld_,
          column,       p.first_view,     p.rows};
}

std::vector<uint32_t> Network::row_plan() const {
  std::vector<uint32_t> plan;
  for (const auto& p : parts_) plan.push_back(p->rows);
  return plan;
}

rt::Recording& Network::recording(Pass pass) {
  const std::vector<uint32_t> plan = row_plan();
  ++recording_uses_;
  for (CachedRecording& c : recordings_)
    if (c.pass == pass && c.plan == plan) {
      c.last_use = recording_uses_;
      return *c.rec;
    }
  constexpr size_t kKept = 8;  // command buffers and descriptor sets of a few plans; the least recently used goes
  if (recordings_.size() >= kKept)
    recordings_.erase(std::min_element(recordings_.begin(), recordings_.end(),
                                       [](auto& a, auto& b) { return a.last_use < b.last_use; }));
  auto rec = std::make_unique<rt::Recording>(ctx_);
  switch (pass) {
    case Pass::TrainLoss: record_forward(*rec, true); break;
    case Pass::TrainGradients:
      record_forward(*rec, true);
      record_backward(*rec);
      break;
    case Pass::TrainStep:
      record_forward(*rec, true);
      record_backward(*rec);
      record_update(*rec);
      break;
    case Pass::Infer: record_forward(*rec, false); break;
    case Pass::InferWithContributions:
      record_forward(*rec, false);
      record_contributions(*rec);
      break;
  }
  rec->finish();
  recordings_.push_back({pass, plan, recording_uses_, std::move(rec)});
  return *recordings_.back().rec;
}

void Network::upload_batch(const float* cells, const float* t_gt, const float* q_gt) {
  const uint64_t row_floats = uint64_t(cells_per_view()) * kInputStride;
  for (auto& p : parts_) {
    const float* part_cells = cells + p->first_view * row_floats;
    if (!opt_.skip_empty_cells) {
      p->x->upload(part_cells, p->views * row_floats * 4);
      continue;
    }
    compact_cells(part_cells, p->cells, kInputStride, compacted_);
    p->rows = compacted_.rows;
    p->x->upload(compacted_.x.data(), size_t(p->rows) * kInputStride * 4);
    p->cell_row->upload(std::span<const int32_t>(compacted_.cell_row));
    p->weight->upload(std::span<const float>(compacted_.weight));
  }
  std::vector<float> t4(size_t(opt_.batch) * 4, 0.f);
  for (uint32_t b = 0; b < opt_.batch; ++b)
    for (int i = 0; i < 3; ++i) t4[b * 4 + i] = t_gt[b * 3 + i];
  t_gt_->upload(std::span<const float>(t4));
  q_gt_->upload(q_gt, size_t(opt_.batch) * 16);
}

void Network::set_step(uint32_t step, float lr) {
  StepState s;
  s.step = step;
  s.lr = lr;
  state_->upload(&s, sizeof s);
}

void Network::upload_parameters(const std::vector<float>& w) {
  if (w.size() != layout_.floats)
    throw std::invalid_argument("network: " + std::to_string(w.size()) + " parameters given, the model has " +
                                std::to_string(layout_.floats));
  params_->upload(std::span<const float>(w));
}

std::vector<float> Network::download_parameters() const {
  std::vector<float> w(layout_.floats);
  params_->download(std::span<float>(w));
  return w;
}

std::vector<float> Network::download_gradients() const {
  std::vector<float> g(layout_.floats);
  grads_->download(std::span<float>(g));
  return g;
}

NetworkState Network::download_state() const {
  auto get = [](const rt::Buffer& b, uint32_t n) {
    std::vector<float> v(n);
    b.download(std::span<float>(v));
    return v;
  };
  return {get(*params_, layout_.floats), get(*adam_m_, layout_.floats), get(*adam_v_, layout_.floats),
          get(*run_mean_, layout_.stat_floats), get(*run_var_, layout_.stat_floats)};
}

void Network::upload_state(const NetworkState& s) {
  auto put = [](rt::Buffer& b, const std::vector<float>& v, uint32_t n, const char* what) {
    if (v.size() != n)
      throw std::invalid_argument(std::string("network state: ") + what + " has " + std::to_string(v.size()) +
                                  " values, the model needs " + std::to_string(n));
    b.upload(std::span<const float>(v));
  };
  put(*params_, s.params, layout_.floats, "parameters");
  put(*adam_m_, s.adam_m, layout_.floats, "Adam m");
  put(*adam_v_, s.adam_v, layout_.floats, "Adam v");
  put(*run_mean_, s.running_mean, layout_.stat_floats, "running mean");
  put(*run_var_, s.running_var, layout_.stat_floats, "running variance");
}

LossValues Network::download_loss() const {
  float v[4];
  loss_values_->download(v, sizeof v);
  return {v[0], v[1], v[2]};
}

void Network::download_poses(std::vector<float>& t, std::vector<float>& q) const {
  std::vector<float> t4(size_t(opt_.batch) * 4);
  t_->download(std::span<float>(t4));
  t.resize(size_t(opt_.batch) * 3);
  for (uint32_t b = 0; b < opt_.batch; ++b)
    for (int i = 0; i < 3; ++i) t[b * 3 + i] = t4[b * 4 + i];
  q.resize(size_t(opt_.batch) * 4);
  q_->download(std::span<float>(q));
}

void Network::record_linear_forward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& x,
                                    const rt::Buffer& y, uint32_t rows, bool relu, bool affine) {
  GemmDims d;
  d.m = rows, d.n = uint32_t(l.shape.out), d.k = uint32_t(l.shape.in);
  d.lda = l.ld_in, d.ldb = l.ld_in, d.ldc = l.ld_out;
  d.b_off = l.weight, d.bias_off = l.bias;
  d.scale_off = l.stat, d.shift_off = layout_.stat_floats + l.stat;
  gemm_.record(rec, GemmOp::NT, d, x, *params_, y, params_.get(), {true, false, relu, affine}, l.shape.name + " fwd",
               affine ? bn_affine_.get() : nullptr);
}

void Network::record_linear_backward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& dy,
                                     const rt::Buffer& x, uint32_t rows, const rt::Buffer* dx, bool accumulate_dx,
                                     bool accumulate_dw) {
  const uint32_t in = uint32_t(l.shape.in), out = uint32_t(l.shape.out);
  GemmDims dw;  // dW (out × in) = dyᵀ · x
  dw.m = out, dw.n = in, dw.k = rows;
  dw.lda = l.ld_out, dw.ldb = l.ld_in, dw.ldc = l.ld_in, dw.c_off = l.weight;
  gemm_.record(rec, GemmOp::TN, dw, dy, x, *grads_, nullptr, {false, accumulate_dw, false}, l.shape.name + " dW");
  GemmDims db;  // db (1 × out) = 1ᵀ · dy
  db.m = 1, db.n = out, db.k = rows;
  db.lda = 4, db.ldb = l.ld_out, db.ldc = l.ld_out, db.c_off = l.bias;
  gemm_.record(rec, GemmOp::TN, db, *ones_, dy, *grads_, nullptr, {false, accumulate_dw, false}, l.shape.name + " db");
  if (dx) {
    GemmDims dd;  // dx (rows × in) = dy · W
    dd.m = rows, dd.n = in, dd.k = out;
    dd.lda = l.ld_out, dd.ldb = l.ld_in, dd.ldc = l.ld_in, dd.b_off = l.weight;
    gemm_.record(rec, GemmOp::NN, dd, dy, *params_, *dx, nullptr, {false, accumulate_dx, false},
                 l.shape.name + " dx");
  }
}

void Network::record_forward(rt::Recording& rec, bool train) {
  const auto branches = model_branches(opt_.config);
  const bool fused = !train && opt_.fuse_inference_batchnorm;
  if (fused) {  // every per-cell batch norm as scale and shift, for the GEMM epilogues below
    bn_.infer_affine(rec, *params_, *run_mean_, *run_var_, *bn_affine_table_, layout_.stat_floats,
                     bn_layer(layout_.layers[0]).eps, *bn_affine_, layout_.stat_floats);
    rec.barrier();
  }
  uint32_t column = 0;  // this branch's first column in the pooled features
  for (size_t k = 0; k < branches.size(); ++k) {
    for (uint32_t depth = 0; depth < 4; ++depth) {
      const uint32_t li = uint32_t(4 * k + depth);
      const LayerParams& l = layout_.layers[li];
      if (fused) {  // linear → ReLU → batch norm in one pass, straight into the batch-norm output
        for (auto& p : parts_)
          record_linear_forward(rec, l, depth == 0 ? *p->x : *p->y[li - 1], *p->y[li], p->rows, true, true);
        rec.barrier();
        continue;
      }
      for (auto& p : parts_)
        record_linear_forward(rec, l, depth == 0 ? *p->x : *p->y[li - 1], *p->a[li], p->rows, true);
      rec.barrier();
      std::vector<BatchNormPart> bn_parts;
      for (auto& p : parts_)
        bn_parts.push_back({p->rows, p->a[li].get(), p->y[li].get(), nullptr, nullptr, p->weight.get()});
      if (train)
        bn_.forward_train(rec, bn_layer(l), bn_parts, *bn_scratch_, bn_total());
      else
        bn_.forward_infer(rec, bn_layer(l), bn_parts);
      rec.barrier();
    }
    for (auto& p : parts_)
      pool_.forward(rec, level_shape(*p, k, column), *p->y[4 * k + 3], *features_, *p->argmax[k], p->cell_row.get());
    column += (1u << (2 * branches[k].level)) * branches[k].channels;
  }
  rec.barrier();

  const uint32_t B = opt_.batch;
  const LayerParams &fc6 = layout_.layer("fc6"), &fc7 = layout_.layer("fc7");
  record_linear_forward(rec, fc6, *features_, *h6_, B, true);
  rec.barrier();
  const rt::Buffer* in7 = h6_.get();
  if (train) {
    ew_.dropout(rec, B * fc6.ld_out, *h6_, *d6_, *state_, layer_seed(opt_.seed, 6), opt_.dropout);
    rec.barrier();
    in7 = d6_.get();
  }
  record_linear_forward(rec, fc7, *in7, *h7_, B, true);
  rec.barrier();
  const rt::Buffer* in8 = h7_.get();
  if (train) {
    ew_.dropout(rec, B * fc7.ld_out, *h7_, *d7_, *state_, layer_seed(opt_.seed, 7), opt_.dropout);
    rec.barrier();
    in8 = d7_.get();
  }
  record_linear_forward(rec, layout_.layer("fc8_t"), *in8, *ht_, B, true);
  record_linear_forward(rec, layout_.layer("fc8_q"), *in8, *hq_, B, true);
  rec.barrier();
  record_linear_forward(rec, layout_.layer("pose_t"), *ht_, *t_, B, false);
  record_linear_forward(rec, layout_.layer("pose_q"), *hq_, *q_, B, false);
  rec.barrier();
  if (train) {
    PoseLossBuffers lb{t_.get(),  q_.get(),  t_gt_.get(), q_gt_.get(), params_.get(),
                       dt_.get(), dq_.get(), grads_.get(), loss_values_.get(), layout_.log_vars, layout_.log_vars};
    loss_.record(rec, B, lb, opt_.norm);
    rec.barrier();
  }
}

void Network::record_backward(rt::Recording& rec) {
  const uint32_t B = opt_.batch;
  const LayerParams &fc6 = layout_.layer("fc6"), &fc7 = layout_.layer("fc7");
  record_linear_backward(rec, layout_.layer("pose_t"), *dt_, *ht_, B, dht_.get(), false, false);
  record_linear_backward(rec, layout_.layer("pose_q"), *dq_, *hq_, B, dhq_.get(), false, false);
  rec.barrier();
  ew_.relu_backward(rec, B * layout_.layer("fc8_t").ld_out, *ht_, *dht_, *dht_);
  ew_.relu_backward(rec, B * layout_.layer("fc8_q").ld_out, *hq_, *dhq_, *dhq_);
  rec.barrier();
  record_linear_backward(rec, layout_.layer("fc8_t"), *dht_, *d7_, B, dd7_.get(), false, false);
  rec.barrier();  // both heads write dd7: the second accumulates
  record_linear_backward(rec, layout_.layer("fc8_q"), *dhq_, *d7_, B, dd7_.get(), true, false);
  rec.barrier();
  ew_.dropout(rec, B * fc7.ld_out, *dd7_, *dh7_, *state_, layer_seed(opt_.seed, 7), opt_.dropout);
  rec.barrier();
  ew_.relu_backward(rec, B * fc7.ld_out, *h7_, *dh7_, *dh7_);
  rec.barrier();
  record_linear_backward(rec, fc7, *dh7_, *d6_, B, dd6_.get(), false, false);
  rec.barrier();
  ew_.dropout(rec, B * fc6.ld_out, *dd6_, *dh6_, *state_, layer_seed(opt_.seed, 6), opt_.dropout);
  rec.barrier();
  ew_.relu_backward(rec, B * fc6.ld_out, *h6_, *dh6_, *dh6_);
  rec.barrier();
  record_linear_backward(rec, fc6, *dh6_, *features_, B, d_features_.get(), false, false);
  rec.barrier();

  const auto branches = model_branches(opt_.config);
  uint32_t column = 0;
  for (size_t k = 0; k < branches.size(); ++k) {
    for (auto& p : parts_)
      pool_.backward(rec, level_shape(*p, k, column), *d_features_, *p->argmax[k], *p->g0, p->cell_row.get());
    column += (1u << (2 * branches[k].level)) * branches[k].channels;
    rec.barrier();
    // g0 holds ∂L/∂y of the current layer; batch-norm backward writes ∂L/∂z (through the ReLU: a = relu(z)) into
    // g1, and the linear backward writes ∂L/∂(its input) back into g0 for the layer below.
    for (int depth = 3; depth >= 0; --depth) {
      const uint32_t li = uint32_t(4 * k + depth);
      const LayerParams& l = layout_.layers[li];
      std::vector<BatchNormPart> bn_parts;
      for (auto& p : parts_)
        bn_parts.push_back({p->rows, p->a[li].get(), nullptr, p->g0.get(), p->g1.get(), p->weight.get()});
      bn_.backward(rec, bn_layer(l), bn_parts, *bn_scratch_, bn_total(), /*relu_mask=*/true);  // a = ReLU output
      rec.barrier();
      for (size_t pi = 0; pi < parts_.size(); ++pi) {
        Part& p = *parts_[pi];
        record_linear_backward(rec, l, *p.g1, depth == 0 ? *p.x : *p.y[li - 1], p.rows, depth == 0 ? nullptr : p.g0.get(),
                               false, pi > 0);
        rec.barrier();  // the next part accumulates into the same dW, db
      }
    }
  }
}

void Network::record_contributions(rt::Recording& rec) {
  const size_t branches = model_branches(opt_.config).size();
  for (auto& p : parts_) {
    rec.fill(*p->contributions, 0);
    for (size_t k = 0; k < branches; ++k) pool_.contributions(rec, level_shape(*p, k, 0), *p->argmax[k], *p->contributions);
  }
  rec.barrier();
}

std::vector<int32_t> Network::download_contributions() const {
  std::vector<int32_t> counts(size_t(opt_.batch) * cells_per_view());
  for (const auto& p : parts_)
    p->contributions->download(counts.data() + size_t(p->first_view) * cells_per_view(), size_t(p->cells) * 4);
  return counts;
}

void Network::record_update(rt::Recording& rec) {
  ew_.adam(rec, layout_.floats, *params_, *grads_, *adam_m_, *adam_v_, *state_, opt_.adam);
  rec.barrier();
}


}  // namespace sppnet::net
