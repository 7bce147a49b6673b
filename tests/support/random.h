#pragma once
// Fresh random test data (never zeros), seeded per test so a failure reproduces.
#include <random>
#include <vector>

namespace sppnet::test {

template <class T = float>
std::vector<T> random_vector(size_t n, uint32_t seed, T lo = T(-1), T hi = T(1)) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<T> v(n);
  for (T& x : v) x = T(u(rng));
  return v;
}

}  // namespace sppnet::test
