#pragma once
// Items [0, n) handed to `threads` workers one at a time (0: one per hardware thread), as SIFT extraction does:
// `work(i)` must only touch item i's own output. Progress is called serialised after each item; the first
// exception stops the workers and is rethrown once they have joined.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sppnet::synth::mapping {

inline void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                         const std::function<void(std::size_t done, std::size_t total)>& progress = {}) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards `error`, `done` and progress calls
  std::exception_ptr error;
  std::size_t done = 0;
  auto worker = [&] {
    for (std::size_t i; !failed && (i = next++) < n;) {
      try {
        work(i);
        std::lock_guard lock(mutex);
        ++done;
        if (progress) progress(done, n);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  const std::size_t hardware = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count = std::min(n, threads > 0 ? static_cast<std::size_t>(threads) : hardware);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sppnet::synth::mapping
