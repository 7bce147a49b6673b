#pragma once
// A pass recorded as a chain of command buffers with host work between them. A data-parallel training step cuts
// its pass where the ranks must exchange sums (batch-norm statistics, gradients): the device work before a cut
// is submitted and waited for, the host step runs, then the next recording. A chain without cuts is one
// recording, submitted once, exactly as a plain Recording.
#include <functional>
#include <memory>
#include <vector>

#include "runtime/recording.h"

namespace sppnet::rt {

class RecordingChain {
 public:
  explicit RecordingChain(Context& ctx);

  Recording& current();                       // the recording being made: dispatches and barriers go here
  void cut(std::function<void()> host_step);  // ends current(); host_step runs after it, before the next one
  void finish();
  void run();                                 // every recording in order, each cut's host step after its own

  size_t cuts() const { return steps_.size(); }
  size_t dispatch_count() const;
  std::vector<Timing> timings() const;        // of every recording, in order; empty unless profiling

 private:
  Context* ctx_;
  std::vector<std::unique_ptr<Recording>> recordings_;
  std::vector<std::function<void()>> steps_;  // steps_[i] runs after recordings_[i]
};

}  // namespace sppnet::rt
