#pragma once
// Records BatchNorm1d over a channels-last map (shaders/batchnorm.comp): training forward with batch statistics
// (and the running-statistics update), inference forward, and the backward pass. Optional per-row weights let one
// row stand for several identical rows (empty grid cells computed once).
#include <cstdint>
#include <memory>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct BatchNormShape {
  uint32_t rows = 0, ch = 0;
  uint32_t ld = 0;          // row stride (multiple of 4; 0 = ch rounded up to 4)
  float eps = 1e-5f;        // PyTorch's defaults
  float momentum = 0.1f;
  float total = 0;          // N = Σ row weights; 0 = rows (unweighted)
  BatchNormShape resolved() const;
  uint32_t chunks() const;  // row chunks of the partial reductions
};

// Per-channel statistics and parameters of one BatchNorm layer (ch floats each).
struct BatchNormTensors {
  const rt::Buffer* gamma;
  const rt::Buffer* beta;
  const rt::Buffer* mean;          // batch statistics written by forward_train, read by backward
  const rt::Buffer* invstd;
  const rt::Buffer* running_mean;  // updated by forward_train, read by forward_infer
  const rt::Buffer* running_var;
};

class BatchNorm {
 public:
  explicit BatchNorm(rt::Context& ctx);

  // Floats of scratch a layer of this shape needs (the partial sums of both passes).
  static uint64_t scratch_floats(const BatchNormShape& s);

  void forward_train(rt::Recording& rec, const BatchNormShape& s, const rt::Buffer& x, const BatchNormTensors& t,
                     const rt::Buffer& y, const rt::Buffer& scratch, const rt::Buffer* weight = nullptr);
  void forward_infer(rt::Recording& rec, const BatchNormShape& s, const rt::Buffer& x, const BatchNormTensors& t,
                     const rt::Buffer& y);
  // dgamma, dbeta are overwritten; dx may not alias dy.
  void backward(rt::Recording& rec, const BatchNormShape& s, const rt::Buffer& x, const BatchNormTensors& t,
                const rt::Buffer& dy, const rt::Buffer& dx, const rt::Buffer& dgamma, const rt::Buffer& dbeta,
                const rt::Buffer& scratch, const rt::Buffer* weight = nullptr);

 private:
  enum Variant { StatsPartial, StatsFinal, Apply, GradPartial, GradFinal, GradApply, Variants };
  const rt::Kernel& kernel(Variant v, bool weighted, bool infer);
  void dispatch(rt::Recording& rec, Variant v, bool weighted, bool infer, const BatchNormShape& s,
                std::vector<const rt::Buffer*> bindings, uint64_t invocations);

  rt::Context& ctx_;
  rt::Buffer dummy_;  // bound where a variant reads nothing
  std::unique_ptr<rt::Kernel> kernels_[Variants][2][2];
};

}  // namespace sppnet::net
