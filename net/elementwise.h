#pragma once
// The element-wise kernels of training: ReLU backward, dropout (forward = backward with the same mask) and the
// Adam update. Each records one dispatch over a flat array of n floats.
#include <cstdint>
#include <memory>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct AdamSettings {
  float beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 1e-5f;
};

class Elementwise {
 public:
  explicit Elementwise(rt::Context& ctx);

  // dx = y > 0 ? dy : 0 (dx may be dy).
  void relu_backward(rt::Recording& rec, uint32_t n, const rt::Buffer& y, const rt::Buffer& dy, const rt::Buffer& dx);
  // y = keep ? x / (1 − p) : 0 with the mask of (seed, state.step, offset + index); the backward pass calls it
  // on dy. `offset`: where these n elements start in the global batch (a data-parallel rank's first element).
  void dropout(rt::Recording& rec, uint32_t n, const rt::Buffer& x, const rt::Buffer& y, const rt::Buffer& state,
               uint32_t seed, float p, uint32_t offset = 0);
  // One Adam step of w with gradient g and moments m, v; step and learning rate come from `state` (StepState).
  void adam(rt::Recording& rec, uint32_t n, const rt::Buffer& w, const rt::Buffer& g, const rt::Buffer& m,
            const rt::Buffer& v, const rt::Buffer& state, const AdamSettings& s);

 private:
  rt::Kernel relu_backward_, dropout_, adam_;
};

}  // namespace sppnet::net
