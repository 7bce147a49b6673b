#pragma once
// Host side of empty-cell skipping (issue: "Empty cells"). An empty grid cell is an all-zero input row; through
// every per-cell layer (linear + ReLU, then batch norm with batch-wide statistics) all empty cells of a batch keep
// identical activations, so the network computes them once. A part of the batch is uploaded compacted:
//   row 0            the shared empty row (zero input), weight = number of empty cells
//   rows 1..filled   the non-empty cells in their order, weight 1
//   rows to `rows`   zero padding, weight 0 (finite activations that nothing reads and no gradient reaches)
// and cell_row maps every grid cell to its row (0 for empty cells). `rows` is 1 + filled rounded up to a quantum
// (at most every cell and the shared row), so batches whose fill differs a little share one recorded command
// buffer, and a full grid costs one row more than the dense computation.
#include <cstdint>
#include <vector>

namespace sppnet::net {

// A row whose every value compares equal to 0 (−0 included): it gives exactly the activations of a zero row.
bool is_empty_cell(const float* row, uint32_t stride);

// Row granularity of a part of `dense_rows` cells: a thirty-second of it (at most ~3 % of padding), in steps of 32.
uint32_t row_quantum(uint32_t dense_rows);
// Rows to allocate so that any fill fits: the dense rows and the shared row.
uint32_t row_capacity(uint32_t dense_rows);

struct CompactedCells {
  uint32_t rows = 0;    // rows to compute (shared row, filled cells, padding)
  uint32_t filled = 0;  // non-empty cells
  std::vector<float> x;         // rows × stride
  std::vector<int32_t> cell_row;  // per cell
  std::vector<float> weight;      // rows
};

// Compacts `cells` (n rows × stride, channels-last) as described above; `out` is reused between batches.
void compact_cells(const float* cells, uint32_t n, uint32_t stride, CompactedCells& out);

}  // namespace sppnet::net
