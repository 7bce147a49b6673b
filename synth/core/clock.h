#pragma once
// The one clock of the project's timings: wall time from a steady clock, in seconds.
#include <chrono>

namespace sppnet::synth {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace sppnet::synth
