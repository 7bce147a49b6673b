// net/reference/spp_pool.h: a hand-made pyramid level with known winners and ties, the contributions count, and
// finite-difference gradients of the pooling at every level on tie-free inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "net/reference/spp_pool.h"
#include "tests/support/compacted_map.h"
#include "tests/support/gradcheck.h"
#include "tests/support/random.h"

namespace sppnet::test {
namespace {

namespace ref = net::reference;

// 2 views on a 4×4 grid, 2 channels, level 1 (2×2 bins of 2×2 cells). Every cell is −1 but a few peaks.
struct HandCase {
  static constexpr size_t batch = 2, grid = 4, ch = 2, rows = batch * grid * grid;
  std::vector<float> x = std::vector<float>(rows * ch, -1.0f);
  HandCase() {
    auto at = [&](size_t row, size_t c) -> float& { return x[row * ch + c]; };
    at(5, 0) = 3;                // view 0, bin (0,0), channel 0: cell (1,1)
    at(10, 0) = 2, at(15, 0) = 2;  // view 0, bin (1,1), channel 0: a tie, row 10 must win
    at(14, 1) = 7;               // view 0, bin (1,1), channel 1: cell (3,2)
    at(23, 0) = 4, at(23, 1) = 5;  // view 1, bin (0,1): cell (1,3) wins both channels
  }
  // Per view: bins (0,0), (0,1), (1,0), (1,1), channels 0 and 1. Untouched bins tie at −1: their first row wins.
  const std::vector<int32_t> argmax = {5, 0, 2, 2, 8, 8, 10, 14, 16, 16, 23, 23, 24, 24, 26, 26};
  const std::vector<float> y = {3, -1, -1, -1, -1, -1, 2, 7, -1, -1, 4, 5, -1, -1, -1, -1};
};

TEST(ReferenceSppPool, HandMadeWinnersAndTies) {
  HandCase h;
  std::vector<float> y(16);
  std::vector<int32_t> argmax(16);
  ref::spp_pool_forward(h.batch, h.grid, h.ch, 1, h.x.data(), y.data(), argmax.data());
  EXPECT_EQ(argmax, h.argmax);
  EXPECT_EQ(y, h.y);

  // Level 0: one bin per view; the overall maximum of each channel.
  std::vector<float> y0(4);
  std::vector<int32_t> a0(4);
  ref::spp_pool_forward(h.batch, h.grid, h.ch, 0, h.x.data(), y0.data(), a0.data());
  EXPECT_EQ(a0, (std::vector<int32_t>{5, 14, 23, 23}));
  EXPECT_EQ(y0, (std::vector<float>{3, 7, 4, 5}));

  // Contributions accumulate over levels.
  std::vector<int32_t> counts(h.rows, 0), want(h.rows, 0);
  ref::spp_contributions(h.batch, h.grid, h.ch, 1, argmax.data(), counts.data());
  ref::spp_contributions(h.batch, h.grid, h.ch, 0, a0.data(), counts.data());
  want[0] = 1, want[2] = 2, want[5] = 1 + 1, want[8] = 2, want[10] = 1, want[14] = 1 + 1, want[16] = 2,
  want[23] = 2 + 2, want[24] = 2, want[26] = 2;
  EXPECT_EQ(counts, want);
}

TEST(ReferenceSppPool, HandMadeBackwardRoutesToWinners) {
  HandCase h;
  std::vector<float> dy(16);
  std::iota(dy.begin(), dy.end(), 1.0f);
  std::vector<float> dx(h.rows * h.ch, 123.0f);  // garbage: the backward overwrites
  ref::spp_pool_backward(h.batch, h.grid, h.ch, 1, dy.data(), h.argmax.data(), dx.data());
  std::vector<float> want(h.rows * h.ch, 0.0f);
  for (size_t i = 0; i < 16; ++i) want[h.argmax[i] * h.ch + i % h.ch] += dy[i];
  EXPECT_EQ(dx, want);
  EXPECT_EQ(dx[5 * 2 + 0], 1.0f);
  EXPECT_EQ(dx[23 * 2 + 1], 12.0f);
  EXPECT_EQ(dx[2 * 2 + 0], 3.0f);
}

// Σ over levels 0–2 of r·y, against central differences, for max and mean bins. Inputs are distinct and at least
// 1e-2 apart, so no step of 1e-5 changes a winner.
TEST(ReferenceSppPool, BackwardMatchesFiniteDifferences) {
  for (const bool mean : {false, true}) {
  SCOPED_TRACE(mean ? "mean bins" : "max bins");
  const size_t batch = 2, grid = 8, ch = 3, rows = batch * grid * grid;
  std::vector<double> x(rows * ch);
  std::iota(x.begin(), x.end(), 0.0);
  std::shuffle(x.begin(), x.end(), std::mt19937(21));
  for (double& v : x) v = -1.0 + 1e-2 * v + 1e-3;
  std::vector<std::vector<double>> r, y;
  std::vector<std::vector<int32_t>> argmax;
  for (int level = 0; level < 3; ++level) {
    const size_t units = batch * (size_t(1) << (2 * level)) * ch;
    r.push_back(random_vector<double>(units, 22 + level));
    y.emplace_back(units);
    argmax.emplace_back(units);
  }
  auto objective = [&] {
    double s = 0;
    for (int level = 0; level < 3; ++level) {
      ref::spp_pool_forward(batch, grid, ch, level, x.data(), y[level].data(), argmax[level].data(), nullptr, mean);
      for (size_t i = 0; i < y[level].size(); ++i) s += r[level][i] * y[level][i];
    }
    return s;
  };
  objective();
  std::vector<double> dx(rows * ch, 0.0), part(rows * ch);
  for (int level = 0; level < 3; ++level) {
    ref::spp_pool_backward(batch, grid, ch, level, r[level].data(), argmax[level].data(), part.data(), nullptr, 0,
                           mean);
    for (size_t i = 0; i < dx.size(); ++i) dx[i] += part[i];
  }
  expect_gradient_near(dx, numeric_gradient(x, objective), "dx");
  }
}

// A compacted map (empty cells sharing row 0) pools exactly as its dense expansion, ties included, and its
// backward gives every row the sum of the dense gradients of the cells that read it.
TEST(ReferenceSppPool, CompactedMapEqualsItsDenseExpansion) {
  const size_t batch = 3, grid = 8, ch = 5, cells = batch * grid * grid;
  for (const bool mean : {false, true})
  for (int level = 0; level < 3; ++level) {
    auto m = compacted_map<double>(cells, ch, 0.5, 3, 40 + level, /*values=*/4);
    const size_t units = batch * (size_t(1) << (2 * level)) * ch;
    std::vector<double> y_dense(units), y(units), dy = random_vector<double>(units, 50 + level);
    std::vector<int32_t> a_dense(units), a(units);
    ref::spp_pool_forward(batch, grid, ch, level, m.dense.data(), y_dense.data(), a_dense.data(), nullptr, mean);
    ref::spp_pool_forward(batch, grid, ch, level, m.compact.data(), y.data(), a.data(), m.cell_row.data(), mean);
    EXPECT_EQ(y, y_dense) << "level " << level;
    EXPECT_EQ(a, a_dense) << "level " << level;

    std::vector<double> dx_dense(cells * ch), dx(m.rows * ch, 7.0), want(m.rows * ch, 0.0);
    ref::spp_pool_backward(batch, grid, ch, level, dy.data(), a_dense.data(), dx_dense.data(), nullptr, 0, mean);
    ref::spp_pool_backward(batch, grid, ch, level, dy.data(), a.data(), dx.data(), m.cell_row.data(), m.rows, mean);
    for (size_t i = 0; i < cells; ++i)
      for (size_t c = 0; c < ch; ++c) want[m.cell_row[i] * ch + c] += dx_dense[i * ch + c];
    for (size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(dx[i], want[i], 1e-12) << "level " << level << " at " << i;
  }
}

}  // namespace
}  // namespace sppnet::test
