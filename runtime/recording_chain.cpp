#include "runtime/recording_chain.h"

namespace sppnet::rt {

RecordingChain::RecordingChain(Context& ctx) : ctx_(&ctx) { recordings_.push_back(std::make_unique<Recording>(ctx)); }

Recording& RecordingChain::current() { return *recordings_.back(); }

void RecordingChain::cut(std::function<void()> host_step) {
  recordings_.back()->finish();  // its end makes the device's writes visible to the host step
  steps_.push_back(std::move(host_step));
  recordings_.push_back(std::make_unique<Recording>(*ctx_));
}

void RecordingChain::finish() { recordings_.back()->finish(); }

void RecordingChain::run() {
  for (size_t i = 0; i < recordings_.size(); ++i) {
    recordings_[i]->run();
    if (i < steps_.size()) steps_[i]();
  }
}

size_t RecordingChain::dispatch_count() const {
  size_t n = 0;
  for (const auto& r : recordings_) n += r->dispatch_count();
  return n;
}

std::vector<Timing> RecordingChain::timings() const {
  std::vector<Timing> all;
  for (const auto& r : recordings_) {
    std::vector<Timing> t = r->timings();
    all.insert(all.end(), t.begin(), t.end());
  }
  return all;
}

}  // namespace sppnet::rt
