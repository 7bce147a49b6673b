#pragma once
// Random encoded batches for the network tests: grid-encoder rows (133 channels in [0, 1]) with some cells empty
// (zero), as real grids are, and random targets (unit quaternions).
#include <cmath>
#include <cstdint>
#include <vector>

#include "net/network.h"
#include "tests/support/random.h"

namespace sppnet::test {

struct Batch {
  std::vector<float> cells, t, q;
};

// By default ~60 % of each view's cells filled; `fill` gives each view its own fraction.
inline Batch random_batch(uint32_t views, uint32_t grid, uint32_t seed, std::vector<float> fill = {}) {
  Batch b;
  const uint32_t rows = views * grid * grid;
  if (fill.empty()) fill.assign(views, 0.6f);
  b.cells.assign(size_t(rows) * net::Network::kInputStride, 0.f);
  auto u = random_vector<float>(size_t(rows) * 134, seed, 0.f, 1.f);
  for (uint32_t r = 0; r < rows; ++r) {
    if (u[size_t(r) * 134 + 133] < 1.f - fill[r / (grid * grid)]) continue;
    for (int c = 0; c < 133; ++c) b.cells[size_t(r) * net::Network::kInputStride + c] = u[size_t(r) * 134 + c];
  }
  b.t = random_vector<float>(views * 3, seed + 1, -2.f, 2.f);
  b.q = random_vector<float>(views * 4, seed + 2);
  for (uint32_t v = 0; v < views; ++v) {
    float n = 0;
    for (int i = 0; i < 4; ++i) n += b.q[v * 4 + i] * b.q[v * 4 + i];
    for (int i = 0; i < 4; ++i) b.q[v * 4 + i] /= std::sqrt(n);
  }
  return b;
}

}  // namespace sppnet::test
