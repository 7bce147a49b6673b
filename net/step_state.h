#pragma once
// The per-step scalars every replayed training step reads from one small device buffer (binding `Step` in
// shaders/dropout.comp and shaders/adam.comp): the host writes it before each replay, nothing is re-recorded.
#include <cstdint>

namespace sppnet::net {

struct StepState {
  uint32_t step = 1;  // 1-based optimizer step (Adam's bias correction; dropout's mask counter)
  float lr = 1e-3f;   // learning rate of this step (the schedule lives on the host)
  uint32_t reserved[2] = {0, 0};
};
static_assert(sizeof(StepState) == 16);

}  // namespace sppnet::net
