#pragma once
// The element-wise kernels of training: ReLU backward and dropout (forward = backward with the same mask). Each
// records one dispatch over a flat array of n floats. Adam, element-wise too, is net/adam.h.
#include <cstdint>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

class Elementwise {
 public:
  explicit Elementwise(rt::Context& ctx);

  // dx = y > 0 ? dy : 0 (dx may be dy).
  void relu_backward(rt::Recording& rec, uint32_t n, const rt::Buffer& y, const rt::Buffer& dy, const rt::Buffer& dx);
  // y = keep ? x / (1 − p) : 0 with the mask of (seed, state.step, offset + index); the backward pass calls it
  // on dy. `offset`: where these n elements start in the global batch (a data-parallel rank's first element).
  void dropout(rt::Recording& rec, uint32_t n, const rt::Buffer& x, const rt::Buffer& y, const rt::Buffer& state,
               uint32_t seed, float p, uint32_t offset = 0);

 private:
  rt::Kernel relu_backward_, dropout_;
};

}  // namespace sppnet::net
