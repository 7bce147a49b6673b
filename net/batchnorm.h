#pragma once
// Records BatchNorm1d over a channels-last map (shaders/batchnorm.comp): training forward with batch statistics
// (and the running-statistics update), inference forward, and the backward pass. A map too large for one buffer
// comes as parts (sub-batches of whole views) whose statistics are combined; optional per-row weights let one row
// stand for several identical rows (empty grid cells computed once).
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

// Where one BatchNorm layer's tensors live (offsets in floats into the model's flat buffers).
struct BatchNormLayer {
  uint32_t ch = 0;
  uint32_t ld = 0;                   // row stride of the map (multiple of 4; 0 = ch rounded up to 4)
  float eps = 1e-5f, momentum = 0.1f;  // PyTorch's defaults
  const rt::Buffer* params = nullptr;  // γ at gamma_off, β at beta_off
  uint32_t gamma_off = 0, beta_off = 0;
  const rt::Buffer* grads = nullptr;   // dγ at dgamma_off, dβ at dbeta_off (backward overwrites them)
  uint32_t dgamma_off = 0, dbeta_off = 0;
  const rt::Buffer* mean = nullptr;    // batch statistics (forward_train writes, backward reads) at stat_off
  const rt::Buffer* invstd = nullptr;
  const rt::Buffer* running_mean = nullptr;  // updated by forward_train, read by forward_infer, at stat_off
  const rt::Buffer* running_var = nullptr;
  uint32_t stat_off = 0;

  uint32_t stride() const { return ld ? ld : (ch + 3) / 4 * 4; }
};

// One part of the map: its rows, input x, and the output of the pass that reads it.
struct BatchNormPart {
  uint32_t rows = 0;
  const rt::Buffer* x = nullptr;       // the layer's input (all passes)
  const rt::Buffer* y = nullptr;       // forward output
  const rt::Buffer* dy = nullptr;      // backward: gradient of y
  const rt::Buffer* dx = nullptr;      // backward: gradient of x (must not alias dy)
  const rt::Buffer* weight = nullptr;  // optional: row r stands for weight[r] rows
};

// The (γ, β) positions of every statistics entry of these layers (2 · count uint32; entries of no layer point at
// position 0, harmless).
std::vector<uint32_t> infer_affine_table(std::span<const BatchNormLayer> layers, uint32_t count);

class BatchNorm {
 public:
  explicit BatchNorm(rt::Context& ctx);

  // Floats of scratch the partial sums of a layer over these parts need.
  static uint64_t scratch_floats(const BatchNormLayer& layer, std::span<const BatchNormPart> parts);

  // `total`: N = Σ row weights over all parts (0: the number of rows). With relu_mask, backward also applies the
  // ReLU that produced x (dx = 0 where x = 0), saving a pass over the map.
  void forward_train(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                     const rt::Buffer& scratch, float total = 0);
  void forward_infer(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts);
  // With `bias`, backward (and apply_gradients) also write Σ dx over every part's rows at bias->offset in
  // layer.grads: the gradient of the bias of the linear layer whose ReLU output x is (each row of dx already stands
  // for its weight's rows), as partial sums of the pass that writes dx instead of a product over dx. `scratch`:
  // scratch_floats(layer, parts) floats, free once dβ and dγ are in layer.grads.
  struct BiasGradient {
    uint32_t offset = 0;
    const rt::Buffer* scratch = nullptr;
  };
  void backward(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                const rt::Buffer& scratch, float total = 0, bool relu_mask = false,
                std::optional<BiasGradient> bias = {});

  // forward_train and backward in halves, for a data-parallel rank whose rows are part of a global batch: the
  // host combines every rank's sums between the halves (net/distributed/batch_moments.h), so only ~3 floats per
  // channel cross ranks. `moments` holds 3 · stride floats: (Σ weights, mean, M2) per channel, the layout of one
  // chunk of partial sums. No barrier after the first halves (the host takes over there).
  static uint64_t moment_floats(const BatchNormLayer& layer) { return 3 * uint64_t(layer.stride()); }
  // The moments of these rows into `moments`.
  void local_moments(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                     const rt::Buffer& scratch, const rt::Buffer& moments);
  // From the moments of the whole batch: batch statistics, running statistics and y, as forward_train.
  void apply_moments(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                     const rt::Buffer& moments, float total);
  // dβ = Σ dy and dγ = Σ dy·x̂ over these rows, into layer.grads.
  void gradient_sums(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                     const rt::Buffer& scratch);
  // dx, once layer.grads holds the whole batch's dβ and dγ, as backward.
  void apply_gradients(rt::Recording& rec, const BatchNormLayer& layer, std::span<const BatchNormPart> parts,
                       float total, bool relu_mask = false, std::optional<BiasGradient> bias = {});
  // The inference maps of many layers in one dispatch, as per-channel scale and shift (net/reference:
  // batchnorm_infer_affine): for every statistics entry i < count, with γ = params[table[2i]] and
  // β = params[table[2i + 1]] (uint32 pairs; see infer_affine_table), affine[i] = scale and
  // affine[shift_base + i] = shift. No barrier after it.
  void infer_affine(rt::Recording& rec, const rt::Buffer& params, const rt::Buffer& running_mean,
                    const rt::Buffer& running_var, const rt::Buffer& table, uint32_t count, float eps,
                    const rt::Buffer& affine, uint32_t shift_base);

  // Whether the apply passes of `layer` store two channel groups at once (32 bytes; the device has shaderInt64 and
  // the row stride is a multiple of 8), which llvmpipe runs faster.
  bool stores_wide(const BatchNormLayer& layer) const;

 private:
  enum Variant {
    StatsPartial, StatsFinal, Apply, GradPartial, GradFinal, GradApply, InferAffine, StatsLocal,
    ApplyWide, GradApplyWide, BiasFinal, Variants
  };
  struct Push;
  const rt::Kernel& kernel(Variant v, bool weighted, bool flag, bool bias_sums);
  // flag: INFER for Apply (and ApplyWide), RELU_MASK for GradApply (and GradApplyWide); bias_sums: BIAS_SUMS for
  // GradApply (and GradApplyWide)
  void dispatch(rt::Recording& rec, Variant v, bool weighted, bool flag, const Push& push,
                std::vector<const rt::Buffer*> bindings, uint64_t invocations, bool bias_sums = false);
  // The passes forward_train and backward are made of (each ends with a barrier unless said otherwise).
  Push push_for(const BatchNormLayer& l, std::span<const BatchNormPart> parts, float total) const;
  void stats_partial(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push,
                     const rt::Buffer& scratch);
  void stats_final(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push,
                   const rt::Buffer& sums);
  void apply(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push);  // none
  void grad_partial_final(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts,
                          Push push, const rt::Buffer& scratch);
  void grad_apply(rt::Recording& rec, const BatchNormLayer& l, std::span<const BatchNormPart> parts, Push push,
                  bool relu_mask, const std::optional<BiasGradient>& bias);  // none, unless with `bias`

  rt::Context& ctx_;
  rt::Buffer dummy_;  // bound where a variant reads nothing
  std::unique_ptr<rt::Kernel> kernels_[Variants][2][2][2];
};

}  // namespace sppnet::net
