#include "net/empty_cells.h"

#include <algorithm>
#include <cstring>

namespace sppnet::net {

bool is_empty_cell(const float* row, uint32_t stride) {
  for (uint32_t c = 0; c < stride; ++c)
    if (row[c] != 0.f) return false;  // NaN compares unequal too: such a row is computed, not skipped
  return true;
}

uint32_t row_quantum(uint32_t dense_rows) {
  const uint32_t step = 32, per_32 = (dense_rows + 31) / 32;
  return std::max(step, (per_32 + step - 1) / step * step);
}

uint32_t row_capacity(uint32_t dense_rows) { return dense_rows + 1; }

void compact_cells(const float* cells, uint32_t n, uint32_t stride, CompactedCells& out) {
  const uint32_t capacity = row_capacity(n);
  out.x.resize(size_t(capacity) * stride);
  out.cell_row.resize(n);
  std::fill_n(out.x.begin(), stride, 0.f);
  uint32_t row = 1;
  for (uint32_t i = 0; i < n; ++i) {
    const float* src = cells + size_t(i) * stride;
    if (is_empty_cell(src, stride)) {
      out.cell_row[i] = 0;
      continue;
    }
    out.cell_row[i] = int32_t(row);
    std::memcpy(&out.x[size_t(row) * stride], src, size_t(stride) * 4);
    ++row;
  }
  out.filled = row - 1;
  const uint32_t q = row_quantum(n);
  out.rows = std::min(capacity, (row + q - 1) / q * q);
  std::fill(out.x.begin() + size_t(row) * stride, out.x.begin() + size_t(out.rows) * stride, 0.f);
  out.weight.assign(out.rows, 0.f);
  out.weight[0] = float(n - out.filled);
  std::fill_n(out.weight.begin() + 1, out.filled, 1.f);
}

}  // namespace sppnet::net
