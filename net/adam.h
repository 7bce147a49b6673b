#pragma once
// The optimizer of training: one Adam step over every parameter in one dispatch (shaders/adam.comp; its CPU twin
// is net/reference/adam.h). Weight decay is the L2 term of torch.optim.Adam, added to the gradient before the
// moments (g + λ·w), not AdamW's decoupled decay: the paper trains with Adam and weight decay 1e-5, and the PyTorch
// peer (scripts/torch_reference.py) uses torch.optim.Adam(weight_decay=1e-5).
#include <cstdint>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct AdamSettings {
  float beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 1e-5f;  // weight_decay: λ of g + λ·w
};

class Adam {
 public:
  explicit Adam(rt::Context& ctx);

  // One Adam step of w with gradient g and moments m, v; step and learning rate come from `state` (StepState).
  void step(rt::Recording& rec, uint32_t n, const rt::Buffer& w, const rt::Buffer& g, const rt::Buffer& m,
            const rt::Buffer& v, const rt::Buffer& state, const AdamSettings& s);

 private:
  rt::Kernel kernel_, kernel4_;  // single elements, whole vec4
};

}  // namespace sppnet::net
