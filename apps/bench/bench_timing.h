#pragma once
// Wall-clock timing shared by the benchmarks: the median of repeated runs (this machine is shared and noisy).
#include <algorithm>
#include <vector>

#include "synth/core/clock.h"

namespace sppnet::apps {

// Median seconds of `reps` calls of f, after `warmup` untimed calls (pipeline compilation, caches, page faults).
template <class F>
double median_seconds(int reps, F&& f, int warmup = 1) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const synth::Clock::time_point t0 = synth::Clock::now();
    f();
    t.push_back(synth::seconds_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace sppnet::apps
