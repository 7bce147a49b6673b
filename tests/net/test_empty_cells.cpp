// net/empty_cells.h: what counts as empty, the compacted layout (shared row, filled rows in order, zero padding),
// the weights, and the row quantum that lets nearby fills share a recording.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <limits>

#include "net/empty_cells.h"

namespace sppnet::test {
namespace {

TEST(EmptyCells, OnlyRowsOfZerosAreEmpty) {
  float zeros[8] = {}, neg_zero[8] = {-0.f, 0.f, -0.f}, tiny[8] = {}, nan[8] = {};
  tiny[7] = 1e-38f;
  nan[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(net::is_empty_cell(zeros, 8));
  EXPECT_TRUE(net::is_empty_cell(neg_zero, 8));  // −0 gives a zero row's activations exactly
  EXPECT_FALSE(net::is_empty_cell(tiny, 8));
  EXPECT_FALSE(net::is_empty_cell(nan, 8));  // computed (and caught as a non-finite loss), never skipped
}

TEST(EmptyCells, QuantumBoundsThePadding) {
  EXPECT_EQ(net::row_quantum(256), 32u);  // one view at grid 16
  EXPECT_EQ(net::row_quantum(256 * 256), 2048u);
  for (uint32_t n : {1u, 7u, 256u, 1024u, 65536u, 76800u}) {
    const uint32_t q = net::row_quantum(n), cap = net::row_capacity(n);
    EXPECT_EQ(q % 32, 0u);
    EXPECT_LE(q, std::max(32u, n / 32 + 32));
    EXPECT_EQ(cap, n + 1) << n;
  }
}

TEST(EmptyCells, CompactionKeepsFilledRowsInOrderBehindTheSharedRow) {
  const uint32_t n = 70, stride = 4;
  std::vector<float> cells(n * stride, 0.f);
  std::vector<uint32_t> filled = {0, 3, 4, 40, 69};
  for (uint32_t i : filled)
    for (uint32_t c = 0; c < stride; ++c) cells[i * stride + c] = float(i * 10 + c + 1);
  net::CompactedCells out;
  out.x.assign(1000, 7.f);  // stale contents from an earlier batch: everything used must be rewritten
  net::compact_cells(cells.data(), n, stride, out);
  EXPECT_EQ(out.filled, filled.size());
  EXPECT_EQ(out.rows, 32u);  // 1 + 5 rounded up to the quantum
  ASSERT_EQ(out.cell_row.size(), n);
  ASSERT_EQ(out.weight.size(), out.rows);
  EXPECT_EQ(out.weight[0], float(n - filled.size()));
  for (uint32_t k = 0; k < filled.size(); ++k) {
    EXPECT_EQ(out.cell_row[filled[k]], int32_t(k + 1));
    EXPECT_EQ(out.weight[k + 1], 1.f);
    for (uint32_t c = 0; c < stride; ++c) EXPECT_EQ(out.x[(k + 1) * stride + c], cells[filled[k] * stride + c]);
  }
  for (uint32_t i = 0; i < n; ++i)
    if (std::find(filled.begin(), filled.end(), i) == filled.end()) {
      EXPECT_EQ(out.cell_row[i], 0) << i;
    }
  for (uint32_t r = uint32_t(filled.size()) + 1; r < out.rows; ++r) EXPECT_EQ(out.weight[r], 0.f);
  for (uint32_t c = 0; c < stride; ++c) EXPECT_EQ(out.x[c], 0.f);  // the shared row: a zero input
  for (size_t i = (filled.size() + 1) * stride; i < size_t(out.rows) * stride; ++i) ASSERT_EQ(out.x[i], 0.f) << i;

  // A full grid still has its shared row (weight 0) and fits the capacity.
  std::vector<float> full(n * stride, 1.f);
  net::compact_cells(full.data(), n, stride, out);
  EXPECT_EQ(out.filled, n);
  EXPECT_EQ(out.weight[0], 0.f);
  EXPECT_EQ(out.rows, n + 1);  // one row more than the dense computation, no padding
}

}  // namespace
}  // namespace sppnet::test
