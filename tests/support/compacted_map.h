#pragma once
// Test maps for empty-cell skipping: a dense channels-last map in which a random subset of cells are "empty" (all
// equal to one shared vector), and its compacted form — row 0 the shared vector, then the other cells in order,
// then padding rows that nothing may read — with cell_row mapping every cell to its row.
#include <cstdint>
#include <random>
#include <vector>

#include "tests/support/random.h"

namespace sppnet::test {

template <class T>
struct CompactedMap {
  std::vector<T> dense;          // cells × ch
  std::vector<T> compact;        // rows × ch: shared row, filled cells, padding
  std::vector<int32_t> cell_row;  // per cell: its row in `compact` (0 for empty cells)
  size_t rows = 0;
};

// `values` (optional) quantises the inputs to that many levels, for ties.
template <class T>
CompactedMap<T> compacted_map(size_t cells, size_t ch, double empty_fraction, size_t padding, uint32_t seed,
                              int values = 0) {
  CompactedMap<T> m;
  auto v = random_vector<T>((cells + 1) * ch, seed);
  if (values)
    for (T& x : v) x = T(std::round((x + 1) * (values - 1) / 2));
  std::mt19937 rng(seed + 1);
  std::bernoulli_distribution empty(empty_fraction);
  m.compact.assign(v.begin(), v.begin() + ch);  // row 0: the shared (empty-cell) vector
  m.cell_row.resize(cells);
  m.dense.resize(cells * ch);
  for (size_t i = 0; i < cells; ++i) {
    const bool is_empty = empty(rng);
    const T* src = is_empty ? v.data() : &v[(i + 1) * ch];
    m.cell_row[i] = is_empty ? 0 : int32_t(m.compact.size() / ch);
    if (!is_empty) m.compact.insert(m.compact.end(), src, src + ch);
    std::copy(src, src + ch, &m.dense[i * ch]);
  }
  m.compact.resize(m.compact.size() + padding * ch, T(1e30));  // padding: must never win nor be written
  m.rows = m.compact.size() / ch;
  return m;
}

}  // namespace sppnet::test
