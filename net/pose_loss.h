#pragma once
// Records Kendall's pose loss and its gradients (shaders/pose_loss.comp) for a batch of head outputs.
#include <cstdint>
#include <memory>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

enum class LossNorm { L2, L1 };

struct PoseLossBuffers {
  const rt::Buffer* t;      // batch × 4 (x y z, pad): the translation head's output
  const rt::Buffer* q;      // batch × 4 (w x y z): the quaternion head's output, unnormalised
  const rt::Buffer* t_gt;   // batch × 4
  const rt::Buffer* q_gt;   // batch × 4, unit
  const rt::Buffer* s;      // s_t, s_q at s_off
  const rt::Buffer* dt;     // batch × 4 (written)
  const rt::Buffer* dq;     // batch × 4 (written)
  const rt::Buffer* ds;     // ds_t, ds_q at ds_off (written)
  const rt::Buffer* loss;   // 3 floats (written): loss, mean translation term, mean rotation term
  uint32_t s_off = 0, ds_off = 0;
};

// A data-parallel rank's share of the loss of a global batch (shaders/pose_loss.comp): means over the global
// batch, and the constant terms (s_t + s_q, and the 1 of their gradients) on one rank only, so that the sums over
// ranks of the loss values and gradients are the one-process values.
struct LossShare {
  uint32_t global_batch = 0;  // 0: the batch recorded (one process)
  bool adds_constants = true;
};

class PoseLossKernel {
 public:
  explicit PoseLossKernel(rt::Context& ctx) : ctx_(ctx) {}
  void record(rt::Recording& rec, uint32_t batch, const PoseLossBuffers& b, LossNorm norm = LossNorm::L2,
              const LossShare& share = {});

 private:
  rt::Context& ctx_;
  std::unique_ptr<rt::Kernel> kernels_[2];
};

}  // namespace sppnet::net
