#pragma once
// What crosses ranks at the cuts of a data-parallel training step (rt::RecordingChain host steps), each a
// download, one collective and an upload:
//   - after a per-cell layer's local batch-norm moments: every rank's (Σw, mean, M2) per channel, gathered and
//     combined (batch_moments.h): 3 · channels floats per rank;
//   - after its local dβ, dγ sums: their sum over ranks, 2 · channels floats;
//   - before Adam: every gradient (~12 MB at 3.06 M parameters) and the three loss values, summed. The dβ, dγ of
//     the batch norms are whole-batch sums already: they cross as zeros from every rank but rank 0.
// Every rank computes the same sums, so every rank's Adam step, parameters and running statistics stay identical.
#include <cstdint>
#include <vector>

#include "net/distributed/communicator.h"
#include "runtime/buffer.h"
#include "synth/core/clock.h"

namespace sppnet::net::distributed {

struct FloatRange {
  uint32_t offset = 0, count = 0;  // in floats
};

class StepExchange {
 public:
  explicit StepExchange(Communicator& ranks) : ranks_(ranks) {}

  // `moments`: 3 · stride floats (BatchNorm::local_moments) → those of the whole batch.
  void combine_moments(rt::Buffer& moments, uint32_t ch, uint32_t stride);
  // Each range of `grads` → its sum over ranks.
  void sum_ranges(rt::Buffer& grads, const std::vector<FloatRange>& ranges);
  // The first `floats` of `grads` and the first three of `loss` → their sums over ranks; `summed` (ranges that
  // sum_ranges made whole-batch already) keep rank 0's values.
  void sum_gradients(rt::Buffer& grads, uint32_t floats, const std::vector<FloatRange>& summed, rt::Buffer& loss);
  // The loss values alone (a pass without gradients).
  void sum_loss(rt::Buffer& loss);

  int rank() const { return ranks_.rank(); }
  // Seconds spent in the exchanges (transfers and collectives, waits for slower ranks included) since the last
  // call: what a step's cuts cost.
  double take_seconds();

 private:
  void add_time(synth::Clock::time_point t0) { seconds_ += synth::seconds_since(t0); }
  Communicator& ranks_;
  std::vector<float> host_, gathered_;
  double seconds_ = 0;
};

}  // namespace sppnet::net::distributed
