#include "net/batchnorm.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

constexpr uint32_t kChunk = 256;  // rows per partial reduction (CHUNK in the shader)
constexpr uint32_t kBindings = 13;
constexpr uint32_t kImageBindings = (1u << 0) | (1u << 1) | (1u << 10);  // x, weights and dy: vec4 texels

const char* shader_name(int v) {
  static const char* names[] = {"bn_stats_partial", "bn_stats_final",  "bn_apply",        "bn_grad_partial",
                                "bn_grad_final",    "bn_grad_apply",   "bn_infer_affine", "bn_stats_local",
                                "bn_apply_wide",    "bn_grad_apply_wide", "bn_bias_final"};
  return names[v];
}

uint32_t chunks_of(uint32_t rows) { return (rows + kChunk - 1) / kChunk; }
constexpr uint32_t kRowsPerInvocation = 128;  // ROWS_PER_INVOCATION of the apply variants
// Invocations of an apply variant: blocks of rows × blocks of channel groups (two vec4 groups when wide: G).
uint64_t apply_invocations(uint32_t rows, uint32_t stride, bool wide) {
  return uint64_t((rows + kRowsPerInvocation - 1) / kRowsPerInvocation) * (stride / 4 / (wide ? 2 : 1));
}

void require(const rt::Buffer* b, uint64_t floats, const char* what) {
  if (!b) throw std::invalid_argument(std::string("batchnorm: no ") + what + " buffer");
  if (floats * 4 > b->bytes())
    throw std::invalid_argument(std::string("batchnorm: ") + what + " buffer '" + b->name() + "' needs " +
                                std::to_string(floats) + " floats");
}

void check_layer(const BatchNormLayer& l, std::span<const BatchNormPart> parts) {
  if (!l.ch || parts.empty()) throw std::invalid_argument("batchnorm: empty map");
  if (l.stride() % 4 || l.stride() < l.ch) throw std::invalid_argument("batchnorm: row stride must be a multiple of 4 ≥ ch");
  require(l.params, uint64_t(std::max(l.gamma_off, l.beta_off)) + l.ch, "parameter");
  for (const rt::Buffer* b : {l.mean, l.invstd, l.running_mean, l.running_var}) require(b, uint64_t(l.stat_off) + l.ch, "statistics");
  bool weighted = parts[0].weight != nullptr;
  for (const BatchNormPart& p : parts) {
    if (!p.rows) throw std::invalid_argument("batchnorm: a part has no rows");
    if ((p.weight != nullptr) != weighted) throw std::invalid_argument("batchnorm: weights on some parts only");
    require(p.x, uint64_t(p.rows) * l.stride(), "input");
    if (p.weight) require(p.weight, p.rows, "weight");
  }
}

}  // namespace

struct BatchNorm::Push {
  uint32_t rows, ch, ld, chunks, chunk_base, total_chunks;
  float eps, momentum, total;
  uint32_t gamma_off, beta_off, dgamma_off, dbeta_off, stat_off;
  uint32_t dbias_off = 0;
};

uint64_t BatchNorm::scratch_floats(const BatchNormLayer& layer, std::span<const BatchNormPart> parts) {
  uint64_t chunks = 0;
  for (const BatchNormPart& p : parts) chunks += chunks_of(p.rows);
  return 3 * chunks * layer.stride();  // three partial arrays of chunks × ld floats
}

BatchNorm::BatchNorm(rt::Context& ctx) : ctx_(ctx), dummy_(ctx, 16, "batchnorm-unused") {}

bool BatchNorm::stores_wide(const BatchNormLayer& layer) const { return ctx_.info().int64 && layer.stride() % 8 == 0; }

const rt::Kernel& BatchNorm::kernel(Variant v, bool weighted, bool flag, bool bias_sums) {
  auto& slot = kernels_[v][weighted][flag][bias_sums];
  if (!slot)
    slot = std::make_unique<rt::Kernel>(
        ctx_, rt::KernelDesc{shader_name(v), kBindings, 0, sizeof(Push),
                             {{0, uint32_t(weighted)},
                              {1, uint32_t((v == Apply || v == ApplyWide) && flag)},
                              {2, kChunk},
                              {3, uint32_t((v == GradApply || v == GradApplyWide) && flag)},
                              {4, uint32_t((v == GradApply || v == GradApplyWide) && bias_sums)}},
                             kImageBindings});
  return *slot;
}

void BatchNorm::dispatch(rt::Recording& rec, Variant v, bool weighted, bool flag, const Push& push,
                         std::vector<const rt::Buffer*> bindings, uint64_t invocations, bool bias_sums) {
  bindings.resize(kBindings, nullptr);
  for (const rt::Buffer*& b : bindings)
    if (!b) b = &dummy_;
  rec.dispatch(kernel(v, weighted, flag, bias_sums), std::span<const rt::Buffer* const>(bindings), push,
               rt::groups_for(invocations, 64), shader_name(v));
}

// Bindings: 0 x | 1 weight | 2 gamma | 3 beta | 4 mean | 5 invstd | 6 running_mean | 7 running_var | 8 partial
//           9 out | 10 dy | 11 dgamma | 12 dbeta   (shaders/batchnorm.comp)

BatchNorm::Push BatchNorm::push_for(const BatchNormLayer& l, std::span<const BatchNormPart> parts, float total) const {
  uint32_t all_rows = 0, total_chunks = 0;
  for (const BatchNormPart& p : parts) all_rows += p.rows, total_chunks += chunks_of(p.rows);
  return {0, l.ch, l.stride(), 0, 0, total_chunks, l.eps, l.momentum, total ? total : float(all_rows),
          l.gamma_off, l.beta_off, l.dgamma_off, l.dbeta_off, l.stat_off};
}

void BatchNorm::stats_partial(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                              Push push, const rt::Buffer& scratch) {
  require(&scratch, scratch_floats(l, parts), "scratch");
  uint32_t base = 0;
  for (const BatchNormPart& p : parts) {
    push.rows = p.rows, push.chunks = chunks_of(p.rows), push.chunk_base = base;
    dispatch(rec, StatsPartial, parts[0].weight, false, push, {p.x, p.weight, nullptr, nullptr, nullptr, nullptr,
                                                               nullptr, nullptr, &scratch},
             uint64_t(push.chunks) * (l.stride() / 4));
    base += push.chunks;
  }
  rec.barrier();
}

void BatchNorm::stats_final(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                            Push push, const rt::Buffer& sums) {
  dispatch(rec, StatsFinal, parts[0].weight, false, push,
           {parts[0].x, nullptr, nullptr, nullptr, l.mean, l.invstd, l.running_mean, l.running_var, &sums}, l.ch);
  rec.barrier();
}

void BatchNorm::apply(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push) {
  const bool wide = stores_wide(l);
  for (const BatchNormPart& p : parts) {
    require(p.y, uint64_t(p.rows) * l.stride(), "output");
    push.rows = p.rows;
    dispatch(rec, wide ? ApplyWide : Apply, parts[0].weight, false, push,
             {p.x, nullptr, l.params, l.params, l.mean, l.invstd, nullptr, nullptr, nullptr, p.y},
             apply_invocations(p.rows, l.stride(), wide));
  }
}

void BatchNorm::forward_train(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                              const rt::Buffer& scratch, float total) {
  check_layer(l, parts);
  const Push push = push_for(l, parts, total);
  stats_partial(rec, l, parts, push, scratch);
  stats_final(rec, l, parts, push, scratch);
  apply(rec, l, parts, push);
}

void BatchNorm::local_moments(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                              const rt::Buffer& scratch, const rt::Buffer& moments) {
  check_layer(l, parts);
  require(&moments, moment_floats(l), "moments");
  const Push push = push_for(l, parts, 0);
  stats_partial(rec, l, parts, push, scratch);
  dispatch(rec, StatsLocal, parts[0].weight, false, push,
           {parts[0].x, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, &scratch, &moments}, l.ch);
}

void BatchNorm::apply_moments(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                              const rt::Buffer& moments, float total) {
  check_layer(l, parts);
  require(&moments, moment_floats(l), "moments");
  Push push = push_for(l, parts, total);
  push.total_chunks = 1;  // the combined moments: one chunk
  stats_final(rec, l, parts, push, moments);
  apply(rec, l, parts, push);
}

void BatchNorm::forward_infer(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts) {
  check_layer(l, parts);
  const bool wide = stores_wide(l);
  Push push{0, l.ch, l.stride(), 0, 0, 0, l.eps, l.momentum, 0, l.gamma_off, l.beta_off, 0, 0, l.stat_off};
  for (const BatchNormPart& p : parts) {
    require(p.y, uint64_t(p.rows) * l.stride(), "output");
    push.rows = p.rows;
    dispatch(rec, wide ? ApplyWide : Apply, false, true, push,
             {p.x, nullptr, l.params, l.params, nullptr, nullptr, l.running_mean, l.running_var, nullptr, p.y},
             apply_invocations(p.rows, l.stride(), wide));
  }
}

std::vector<uint32_t> infer_affine_table(std::span<const BatchNormLayer> layers, uint32_t count) {
  std::vector<uint32_t> table(2 * size_t(count), 0);
  for (const BatchNormLayer& l : layers) {
    if (uint64_t(l.stat_off) + l.ch > count) throw std::invalid_argument("batchnorm: a layer's statistics pass the table");
    for (uint32_t c = 0; c < l.ch; ++c) {
      table[2 * size_t(l.stat_off + c)] = l.gamma_off + c;
      table[2 * size_t(l.stat_off + c) + 1] = l.beta_off + c;
    }
  }
  return table;
}

void BatchNorm::infer_affine(rt::Recording& rec, const rt::Buffer& params, const rt::Buffer& running_mean,
                             const rt::Buffer& running_var, const rt::Buffer& table, uint32_t count, float eps,
                             const rt::Buffer& affine, uint32_t shift_base) {
  if (!count) throw std::invalid_argument("batchnorm: no statistics to map");
  for (const rt::Buffer* b : {&running_mean, &running_var}) require(b, count, "statistics");
  require(&table, 2 * uint64_t(count), "table");
  require(&affine, uint64_t(shift_base) + count, "affine");
  Push push{count, 0, 0, 0, shift_base, 0, eps, 0, 0, 0, 0, 0, 0, 0};
  dispatch(rec, InferAffine, false, false, push,
           {nullptr, nullptr, &params, &params, nullptr, nullptr, &running_mean, &running_var, &table, &affine}, count);
}

void BatchNorm::grad_partial_final(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                                   Push push, const rt::Buffer& scratch) {
  require(&scratch, scratch_floats(l, parts), "scratch");
  require(l.grads, uint64_t(std::max(l.dgamma_off, l.dbeta_off)) + l.ch, "gradient");
  const bool weighted = parts[0].weight;
  uint32_t base = 0;
  for (const BatchNormPart& p : parts) {
    require(p.dy, uint64_t(p.rows) * l.stride(), "output-gradient");
    push.rows = p.rows, push.chunks = chunks_of(p.rows), push.chunk_base = base;
    dispatch(rec, GradPartial, weighted, false, push, {p.x, p.weight, nullptr, nullptr, l.mean, l.invstd, nullptr,
                                                       nullptr, &scratch, nullptr, p.dy},
             uint64_t(push.chunks) * (l.stride() / 4));
    base += push.chunks;
  }
  rec.barrier();
  dispatch(rec, GradFinal, weighted, false, push,
           {parts[0].x, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, &scratch, nullptr, parts[0].dy,
            l.grads, l.grads},
           l.ch);
}

void BatchNorm::grad_apply(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push,
                           bool relu_mask, const std::optional<BiasGradient>& bias) {
  const bool wide = stores_wide(l);
  if (bias) {
    require(bias->scratch, scratch_floats(l, parts), "scratch");
    require(l.grads, uint64_t(bias->offset) + l.ch, "gradient");
  }
  uint32_t base = 0;  // with `bias`: the part's first block of rows among every part's (BiasFinal sums them all)
  for (const BatchNormPart& p : parts) {
    require(p.dx, uint64_t(p.rows) * l.stride(), "input-gradient");
    push.rows = p.rows, push.chunk_base = base;
    dispatch(rec, wide ? GradApplyWide : GradApply, parts[0].weight, relu_mask, push,
             {p.x, p.weight, l.params, nullptr, l.mean, l.invstd, nullptr, nullptr, bias ? bias->scratch : nullptr,
              p.dx, p.dy, l.grads, l.grads},
             apply_invocations(p.rows, l.stride(), wide), bias.has_value());
    base += (p.rows + kRowsPerInvocation - 1) / kRowsPerInvocation;
  }
  if (!bias) return;
  rec.barrier();
  push.total_chunks = base, push.dbias_off = bias->offset;
  dispatch(rec, BiasFinal, false, false, push,
           {parts[0].x, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, bias->scratch, nullptr,
            parts[0].dy, l.grads, l.grads},
           l.ch);
}

void BatchNorm::backward(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                         const rt::Buffer& scratch, float total, bool relu_mask, std::optional<BiasGradient> bias) {
  check_layer(l, parts);
  const Push push = push_for(l, parts, total);
  grad_partial_final(rec, l, parts, push, scratch);
  rec.barrier();
  grad_apply(rec, l, parts, push, relu_mask, bias);
}

void BatchNorm::gradient_sums(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                              const rt::Buffer& scratch) {
  check_layer(l, parts);
  grad_partial_final(rec, l, parts, push_for(l, parts, 0), scratch);
}

void BatchNorm::apply_gradients(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                                float total, bool relu_mask, std::optional<BiasGradient> bias) {
  check_layer(l, parts);
  grad_apply(rec, l, parts, push_for(l, parts, total), relu_mask, bias);
}

}  // namespace sppnet::net
