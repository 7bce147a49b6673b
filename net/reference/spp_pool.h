#pragma once
// CPU twin of shaders/spp_pool.comp: one level of the spatial pyramid, max pooling of a channels-last
// (batch·grid·grid × ch) map into 2^level × 2^level bins per view, as max_pool2d(y, grid >> level); or, with
// `mean`, each bin's mean over its cells (avg_pool2d), argmax still naming each unit's largest cell.
//
// Compacted maps (empty-cell skipping): with `cell_row` (batch·grid·grid entries; null = identity) grid cell i
// reads map row cell_row[i], so the empty cells of a batch can all share one row. Winners are always grid cells,
// and the backward pass sums the gradients of every cell that shares a row into it.
#include <cassert>
#include <cstddef>
#include <cstdint>

namespace sppnet::net::reference {

// y and argmax are batch × (b·b·ch), b = 2^level, index view·(b·b·ch) + (by·b + bx)·ch + c. argmax holds the input
// row (view·G·G + cy·G + cx) of the winner; on ties the lowest row wins, so kernels must scan in the same order or
// break ties by row.
template <class T>
void spp_pool_forward(size_t batch, size_t grid, size_t ch, int level, const T* x, T* y, int32_t* argmax,
                      const int32_t* cell_row = nullptr, bool mean = false) {
  const size_t b = size_t(1) << level, cell = grid / b;
  assert(cell * b == grid && "the grid must split evenly into the level's bins");
  auto at = [&](size_t c_row, size_t c) { return x[(cell_row ? size_t(cell_row[c_row]) : c_row) * ch + c]; };
  for (size_t v = 0; v < batch; ++v)
    for (size_t by = 0; by < b; ++by)
      for (size_t bx = 0; bx < b; ++bx)
        for (size_t c = 0; c < ch; ++c) {
          const size_t out = v * b * b * ch + (by * b + bx) * ch + c;
          size_t best = v * grid * grid + by * cell * grid + bx * cell;
          T sum = T(0);
          // Rows ascend in this scan (y outer, x inner), so a strict > keeps the lowest row on ties.
          for (size_t cy = by * cell; cy < (by + 1) * cell; ++cy)
            for (size_t cx = bx * cell; cx < (bx + 1) * cell; ++cx) {
              const size_t row = v * grid * grid + cy * grid + cx;
              sum += at(row, c);
              if (at(row, c) > at(best, c)) best = row;
            }
          y[out] = mean ? sum / T(cell * cell) : at(best, c);
          argmax[out] = int32_t(best);
        }
}

// dx (map_rows × ch; 0: batch·grid·grid rows) is overwritten: zero except dy routed to each unit's winning cell's
// row (summed where cells share a row); with `mean`, dy / cells to every cell of the unit's bin.
template <class T>
void spp_pool_backward(size_t batch, size_t grid, size_t ch, int level, const T* dy, const int32_t* argmax,
                       T* dx, const int32_t* cell_row = nullptr, size_t map_rows = 0, bool mean = false) {
  const size_t b = size_t(1) << level, units = batch * b * b * ch;
  for (size_t i = 0; i < (map_rows ? map_rows : batch * grid * grid) * ch; ++i) dx[i] = T(0);
  if (mean) {
    const size_t cell = grid / b;
    for (size_t v = 0; v < batch; ++v)
      for (size_t cy = 0; cy < grid; ++cy)
        for (size_t cx = 0; cx < grid; ++cx) {
          const size_t at = v * grid * grid + cy * grid + cx, row = cell_row ? size_t(cell_row[at]) : at;
          const size_t unit = v * b * b * ch + ((cy / cell) * b + cx / cell) * ch;
          for (size_t c = 0; c < ch; ++c) dx[row * ch + c] += dy[unit + c] / T(cell * cell);
        }
    return;
  }
  for (size_t i = 0; i < units; ++i) {
    const size_t row = cell_row ? size_t(cell_row[argmax[i]]) : size_t(argmax[i]);
    dx[row * ch + i % ch] += dy[i];
  }
}

// counts[row] += the number of units (bin, channel) that row wins at this level. Accumulates across levels; the
// caller zeroes counts. A row with count 0 gets no gradient from the pyramid.
inline void spp_contributions(size_t batch, size_t grid, size_t ch, int level, const int32_t* argmax,
                              int32_t* counts) {
  (void)grid;  // the winners already name rows; kept for a signature parallel to the kernels
  const size_t b = size_t(1) << level, units = batch * b * b * ch;
  for (size_t i = 0; i < units; ++i) ++counts[argmax[i]];
}

}  // namespace sppnet::net::reference
