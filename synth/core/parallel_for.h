#pragma once
// The one parallel loop of the project: items [0, n) handed to `threads` workers in order from an atomic counter
// (0 or less: one per hardware thread). `work(i)` must write only item i's own output, so the outcome never
// depends on the thread count. `progress(done, total)`, when given, is called serialised after each item. The
// first exception stops the workers and is rethrown once they have joined.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sppnet::synth {

using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

inline void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                         const ProgressFn& progress = {}) {
  if (n == 0) return;
  const std::size_t hardware = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count = std::min(n, threads > 0 ? static_cast<std::size_t>(threads) : hardware);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards `error`, `done` and the progress calls
  std::exception_ptr error;
  std::size_t done = 0;
  auto worker = [&] {
    for (std::size_t i; !failed && (i = next++) < n;) {
      try {
        work(i);
        if (progress) {
          std::lock_guard lock(mutex);
          progress(++done, n);
        }
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sppnet::synth
