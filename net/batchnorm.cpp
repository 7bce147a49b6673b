#include "net/batchnorm.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

constexpr uint32_t kChunk = 256;  // rows per partial reduction (CHUNK in the shader)
constexpr uint32_t kBindings = 13;
constexpr uint32_t kTexelBindings = (1u << 0) | (1u << 10);  // x and dy are read as vec4 texels

struct BnPush {
  uint32_t rows, ch, ld, chunks;
  float eps, momentum, total;
};

const char* shader_name(int v) {
  static const char* names[] = {"bn_stats_partial", "bn_stats_final", "bn_apply",
                                "bn_grad_partial",  "bn_grad_final",  "bn_grad_apply"};
  return names[v];
}

void require(const rt::Buffer& b, uint64_t floats, const char* what) {
  if (floats * 4 > b.bytes())
    throw std::invalid_argument(std::string("batchnorm: ") + what + " buffer '" + b.name() + "' needs " +
                                std::to_string(floats) + " floats");
}

}  // namespace

BatchNormShape BatchNormShape::resolved() const {
  BatchNormShape s = *this;
  if (!s.ld) s.ld = (ch + 3) / 4 * 4;
  if (!s.total) s.total = float(rows);
  if (!rows || !ch) throw std::invalid_argument("batchnorm: empty map");
  if (s.ld % 4 || s.ld < ch) throw std::invalid_argument("batchnorm: row stride must be a multiple of 4 ≥ ch");
  return s;
}

uint32_t BatchNormShape::chunks() const { return (rows + kChunk - 1) / kChunk; }

uint64_t BatchNorm::scratch_floats(const BatchNormShape& shape) {
  BatchNormShape s = shape.resolved();
  return 3ull * s.chunks() * s.ld;  // three partial arrays of chunks × ld floats
}

BatchNorm::BatchNorm(rt::Context& ctx) : ctx_(ctx), dummy_(ctx, 16, "batchnorm-unused") {}

const rt::Kernel& BatchNorm::kernel(Variant v, bool weighted, bool infer) {
  auto& slot = kernels_[v][weighted][infer];
  if (!slot)
    slot = std::make_unique<rt::Kernel>(
        ctx_, rt::KernelDesc{shader_name(v), kBindings, kTexelBindings, sizeof(BnPush),
                             {{0, uint32_t(weighted)}, {1, uint32_t(infer)}, {2, kChunk}}});
  return *slot;
}

void BatchNorm::dispatch(rt::Recording& rec, Variant v, bool weighted, bool infer, const BatchNormShape& s,
                         std::vector<const rt::Buffer*> bindings, uint64_t invocations) {
  bindings.resize(kBindings, nullptr);
  for (const rt::Buffer*& b : bindings)
    if (!b) b = &dummy_;
  BnPush push{s.rows, s.ch, s.ld, s.chunks(), s.eps, s.momentum, s.total};
  rec.dispatch(kernel(v, weighted, infer), std::span<const rt::Buffer* const>(bindings), push,
               {uint32_t((invocations + 63) / 64), 1, 1}, shader_name(v));
}

void BatchNorm::forward_train(rt::Recording& rec, const BatchNormShape& shape, const rt::Buffer& x,
                              const BatchNormTensors& t, const rt::Buffer& y, const rt::Buffer& scratch,
                              const rt::Buffer* weight) {
  BatchNormShape s = shape.resolved();
  require(x, uint64_t(s.rows) * s.ld, "input");
  require(y, uint64_t(s.rows) * s.ld, "output");
  require(scratch, scratch_floats(s), "scratch");
  if (weight) require(*weight, s.rows, "weight");
  dispatch(rec, StatsPartial, weight, false, s,
           {&x, weight, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, &scratch},
           uint64_t(s.chunks()) * (s.ld / 4));
  rec.barrier();
  dispatch(rec, StatsFinal, weight, false, s,
           {&x, weight, nullptr, nullptr, t.mean, t.invstd, t.running_mean, t.running_var, &scratch},
           s.ch);
  rec.barrier();
  dispatch(rec, Apply, weight, false, s, {&x, weight, t.gamma, t.beta, t.mean, t.invstd, nullptr, nullptr, nullptr, &y},
           uint64_t(s.rows) * (s.ld / 4));
}

void BatchNorm::forward_infer(rt::Recording& rec, const BatchNormShape& shape, const rt::Buffer& x,
                              const BatchNormTensors& t, const rt::Buffer& y) {
  BatchNormShape s = shape.resolved();
  require(x, uint64_t(s.rows) * s.ld, "input");
  require(y, uint64_t(s.rows) * s.ld, "output");
  dispatch(rec, Apply, false, true, s,
           {&x, nullptr, t.gamma, t.beta, nullptr, nullptr, t.running_mean, t.running_var, nullptr, &y},
           uint64_t(s.rows) * (s.ld / 4));
}

void BatchNorm::backward(rt::Recording& rec, const BatchNormShape& shape, const rt::Buffer& x,
                         const BatchNormTensors& t, const rt::Buffer& dy, const rt::Buffer& dx,
                         const rt::Buffer& dgamma, const rt::Buffer& dbeta, const rt::Buffer& scratch,
                         const rt::Buffer* weight) {
  BatchNormShape s = shape.resolved();
  require(dy, uint64_t(s.rows) * s.ld, "output-gradient");
  require(dx, uint64_t(s.rows) * s.ld, "input-gradient");
  require(scratch, scratch_floats(s), "scratch");
  std::vector<const rt::Buffer*> common = {&x,       weight,  t.gamma, nullptr, t.mean, t.invstd, nullptr,
                                           nullptr,  &scratch, nullptr, &dy,     &dgamma, &dbeta};
  dispatch(rec, GradPartial, weight, false, s, common, uint64_t(s.chunks()) * (s.ld / 4));
  rec.barrier();
  dispatch(rec, GradFinal, weight, false, s, common, s.ch);
  rec.barrier();
  common[9] = &dx;
  dispatch(rec, GradApply, weight, false, s, common, uint64_t(s.rows) * (s.ld / 4));
}

}  // namespace sppnet::net
