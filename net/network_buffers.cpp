#include "net/network_buffers.h"

#include <algorithm>
#include <bit>
#include <span>
#include <stdexcept>
#include <string>

#include "net/empty_cells.h"
#include "net/grid_encoder.h"
#include "net/step_state.h"
#include "runtime/recording.h"

namespace sppnet::net {
namespace {

// Makes buffers (at least 4 floats each) and records the fill each starts with; run() fills them all at once.
class BufferFactory {
 public:
  explicit BufferFactory(rt::Context& ctx) : ctx_(ctx), fills_(ctx) {}

  rt::Buffer zeroed(uint64_t floats, const std::string& name) { return filled(floats, name, 0.f); }
  rt::Buffer filled(uint64_t floats, const std::string& name, float value) {
    rt::Buffer b = unfilled(floats, name);
    fills_.fill(b, std::bit_cast<uint32_t>(value));
    return b;
  }
  // For buffers written (uploaded, or by every pass before it reads them) before anything reads them.
  rt::Buffer unfilled(uint64_t floats, const std::string& name) {
    return rt::Buffer(ctx_, std::max<uint64_t>(floats, 4) * 4, name);
  }
  // Submits the fills; every buffer made must still exist (moving one keeps its device buffer).
  void run() { fills_.run(); }

 private:
  rt::Context& ctx_;
  rt::Recording fills_;
};

// Row length of the widest per-cell tensor: the input or a convolution's output.
uint32_t widest_per_cell_row(const ParameterLayout& layout) {
  uint32_t widest = std::max(kEncodedLd, layout.first_layers().ld_out);
  for (const LayerParams& l : layout.layers)
    if (l.shape.per_cell) widest = std::max(widest, l.ld_out);
  return widest;
}

std::vector<PartBuffers> make_parts(BufferFactory& make, rt::Context& ctx, const NetworkOptions& opt,
                                    const ParameterLayout& layout) {
  const uint32_t cells = uint32_t(opt.config.grid * opt.config.grid), batch = opt.batch;
  const uint32_t widest = widest_per_cell_row(layout);
  const uint64_t range = ctx.info().max_storage_buffer_range, view_bytes = uint64_t(cells) * widest * 4;
  uint32_t per_part = uint32_t(std::min<uint64_t>(batch, range / view_bytes));
  if (opt.max_part_views) per_part = std::min(per_part, opt.max_part_views);
  auto part_rows = [&](uint32_t views) { return opt.skip_empty_cells ? row_capacity(views * cells) : views * cells; };
  while (per_part > 0 && uint64_t(part_rows(per_part)) * widest * 4 > range) --per_part;
  if (per_part == 0) throw std::length_error("network: one view's activations exceed maxStorageBufferRange");

  std::vector<PartBuffers> parts;
  for (uint32_t first = 0; first < batch; first += per_part) {
    const uint32_t views = std::min(per_part, batch - first), part_cells = views * cells;
    const uint64_t rows = part_rows(views);
    const LayerParams grouped = layout.first_layers();
    std::vector<std::vector<ConvActivations>> convs(layout.branches.size());
    std::vector<rt::Buffer> argmax;
    for (size_t k = 0; k < layout.branches.size(); ++k) {
      for (uint32_t depth = 1; depth < uint32_t(kConvsPerBranch); ++depth) {
        const LayerParams& l = layout.conv_layer(k, depth);
        convs[k].push_back({.relu_out = make.zeroed(rows * l.ld_out, l.shape.name + " relu"),
                            .bn_out = make.zeroed(rows * l.ld_out, l.shape.name + " bn")});
      }
      const BranchShape& b = layout.branches[k];  // views · bins · channels winners
      argmax.push_back(make.unfilled(uint64_t(views) * (1u << (2 * b.level)) * b.channels, "argmax"));
    }
    parts.push_back({
        .first_view = first,
        .views = views,
        .cells = part_cells,
        .capacity = uint32_t(rows),
        .rows = uint32_t(rows),
        .first_ld = grouped.ld_out,
        .input = make.zeroed(rows * kEncodedLd, "input"),
        .first = {.relu_out = make.zeroed(rows * grouped.ld_out, grouped.shape.name + " relu"),
                  .bn_out = make.zeroed(rows * grouped.ld_out, grouped.shape.name + " bn")},
        .convs = std::move(convs),
        .d_bn_out = make.zeroed(rows * widest, "d bn out"),
        .d_linear_out = make.zeroed(rows * widest, "d linear out"),
        .d_first_bn_out = make.zeroed(rows * grouped.ld_out, "d first bn out"),
        .pool_argmax = std::move(argmax),
        .contributions = make.unfilled(part_cells, "contributions"),
        .cell_row = opt.skip_empty_cells ? std::make_unique<rt::Buffer>(make.zeroed(part_cells, "cell rows")) : nullptr,
        .row_weight = opt.skip_empty_cells ? std::make_unique<rt::Buffer>(make.zeroed(rows, "row weights")) : nullptr,
    });
  }
  return parts;
}

// The batch-norm offsets of a per-cell layer, before any buffer exists (the inference table needs only these).
BatchNormLayer batch_norm_offsets(const LayerParams& l) {
  BatchNormLayer b;
  b.ch = uint32_t(l.shape.out);
  b.ld = l.ld_out;
  b.gamma_off = l.gamma, b.beta_off = l.beta;
  b.dgamma_off = l.gamma, b.dbeta_off = l.beta;
  b.stat_off = l.stat;
  return b;
}

BatchNormBuffers make_batch_norm(BufferFactory& make, const ParameterLayout& layout,
                                 const std::vector<PartBuffers>& parts) {
  uint64_t chunks = 0;
  for (const PartBuffers& p : parts) chunks += (p.capacity + 255) / 256;
  std::vector<BatchNormLayer> per_cell;
  for (const LayerParams& l : layout.layers)
    if (l.shape.per_cell) per_cell.push_back(batch_norm_offsets(l));
  const std::vector<uint32_t> table = infer_affine_table(per_cell, layout.stat_floats);
  BatchNormBuffers b{
      .batch_mean = make.zeroed(layout.stat_floats, "bn mean"),
      .batch_invstd = make.zeroed(layout.stat_floats, "bn invstd"),
      .running_mean = make.zeroed(layout.stat_floats, "bn running mean"),
      .running_var = make.filled(layout.stat_floats, "bn running var", 1.f),
      .scratch = make.unfilled(3 * chunks * widest_per_cell_row(layout), "bn scratch"),
      .inference_affine = make.unfilled(2 * uint64_t(layout.stat_floats), "bn inference scale, shift"),
      .inference_affine_table = make.unfilled(table.size(), "bn inference table"),
  };
  b.inference_affine_table.upload(std::span<const uint32_t>(table));
  return b;
}

}  // namespace

BatchNormLayer NetworkBuffers::batch_norm_layer(const LayerParams& l) const {
  BatchNormLayer b = batch_norm_offsets(l);
  b.params = &parameters.params;
  b.grads = &parameters.grads;
  b.mean = &batch_norm.batch_mean, b.invstd = &batch_norm.batch_invstd;
  b.running_mean = &batch_norm.running_mean, b.running_var = &batch_norm.running_var;
  return b;
}

NetworkBuffers allocate_network_buffers(rt::Context& ctx, const NetworkOptions& options,
                                        const ParameterLayout& layout) {
  BufferFactory make(ctx);
  std::vector<PartBuffers> parts = make_parts(make, ctx, options, layout);
  const uint32_t P = layout.floats;
  const uint64_t B = options.batch;
  // A batch-level tensor: the input (rows ld_in) or the output (rows ld_out) of `layer`.
  auto batch_tensor = [&](const char* layer, bool output, const std::string& name) {
    const LayerParams& l = layout.layer(layer);
    return make.zeroed(B * (output ? l.ld_out : l.ld_in), name);
  };
  const uint32_t ones_rows = std::max(parts[0].capacity, options.batch);
  BatchNormBuffers batch_norm = make_batch_norm(make, layout, parts);
  NetworkBuffers b{
      .parameters = {.params = make.unfilled(P, "parameters"),
                     .grads = make.zeroed(P, "gradients"),
                     .adam_m = make.zeroed(P, "adam m"),
                     .adam_v = make.zeroed(P, "adam v")},
      .batch_norm = std::move(batch_norm),
      .parts = std::move(parts),
      .activations = {.features = batch_tensor("fc6", false, "features"),
                      .fc6_out = batch_tensor("fc6", true, "fc6 out"),
                      .fc6_dropped = batch_tensor("fc6", true, "fc6 dropped"),
                      .fc7_out = batch_tensor("fc7", true, "fc7 out"),
                      .fc7_dropped = batch_tensor("fc7", true, "fc7 dropped"),
                      .fc8_t_out = batch_tensor("fc8_t", true, "fc8_t out"),
                      .fc8_q_out = batch_tensor("fc8_q", true, "fc8_q out"),
                      .pose_t = batch_tensor("pose_t", true, "pose t"),
                      .pose_q = batch_tensor("pose_q", true, "pose q")},
      .gradients = {.d_features = batch_tensor("fc6", false, "d features"),
                    .d_fc6_out = batch_tensor("fc6", true, "d fc6 out"),
                    .d_fc6_dropped = batch_tensor("fc6", true, "d fc6 dropped"),
                    .d_fc7_out = batch_tensor("fc7", true, "d fc7 out"),
                    .d_fc7_dropped = batch_tensor("fc7", true, "d fc7 dropped"),
                    .d_fc8_t_out = batch_tensor("fc8_t", true, "d fc8_t out"),
                    .d_fc8_q_out = batch_tensor("fc8_q", true, "d fc8_q out"),
                    .d_pose_t = batch_tensor("pose_t", true, "d pose t"),
                    .d_pose_q = batch_tensor("pose_q", true, "d pose q")},
      .loss = {.t_target = make.zeroed(B * 4, "t target"),
               .q_target = make.zeroed(B * 4, "q target"),
               .values = make.zeroed(4, "loss")},
      .step_state = make.unfilled(sizeof(StepState) / 4, "step state"),
      .ones = make.filled(uint64_t(ones_rows) * 4, "ones", 1.f),
  };
  make.run();
  // Until a batch is uploaded, every part holds an all-empty batch: the zeroed cell rows point at the zero row 0,
  // which stands for every cell.
  if (options.skip_empty_cells)
    for (PartBuffers& p : b.parts) {
      p.rows = std::min(p.capacity, row_quantum(p.cells));
      const float empty = float(p.cells);
      p.row_weight->upload(&empty, sizeof empty);
    }
  return b;
}

}  // namespace sppnet::net
