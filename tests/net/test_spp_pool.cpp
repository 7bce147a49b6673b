// shaders/spp_pool.comp against net/reference/spp_pool.h: pooled values, winners (ties included), the backward
// routing and the contribution counts, for every level, with padded rows and a concatenated output.
#include <gtest/gtest.h>

#include <cmath>

#include "net/reference/spp_pool.h"
#include "net/spp_pool.h"
#include "tests/support/compacted_map.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using SppPoolKernels = VulkanTest;

// Packs a tight (rows × ch) matrix into rows of stride ld, the padding filled with a huge value that must never win.
std::vector<float> padded(const std::vector<float>& tight, size_t rows, size_t ch, size_t ld) {
  std::vector<float> out(rows * ld, 1e30f);
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < ch; ++c) out[r * ld + c] = tight[r * ch + c];
  return out;
}

void check_level(rt::Context& ctx, uint32_t batch, uint32_t grid, uint32_t ch, uint32_t level, bool ties,
                 uint32_t seed, bool mean = false) {
  const uint32_t ld = (ch + 3) / 4 * 4, rows = batch * grid * grid, b2 = 1u << (2 * level);
  auto x = random_vector<float>(size_t(rows) * ch, seed);
  if (ties)
    for (float& v : x) v = std::round(v * 2.f);  // five distinct values: many ties
  std::vector<float> want_y(size_t(batch) * b2 * ch), dy = random_vector<float>(want_y.size(), seed + 1);
  std::vector<int32_t> want_arg(want_y.size());
  net::reference::spp_pool_forward<float>(batch, grid, ch, level, x.data(), want_y.data(), want_arg.data(), nullptr,
                                          mean);
  std::vector<float> want_dx(size_t(rows) * ch);
  net::reference::spp_pool_backward<float>(batch, grid, ch, level, dy.data(), want_arg.data(), want_dx.data(),
                                           nullptr, 0, mean);
  std::vector<int32_t> want_counts(rows, 0);
  net::reference::spp_contributions(batch, grid, ch, level, want_arg.data(), want_counts.data());

  // The level sits at column 5·4 = 20 of a wider feature row, as inside the fc6 input.
  net::SppLevelShape s{batch, grid, ch, ld, level, b2 * ch + 28, 20};
  s.mean = mean;
  auto xp = padded(x, rows, ch, ld);
  std::vector<float> dyp(size_t(batch) * s.y_ld, 0.f);
  for (uint32_t v = 0; v < batch; ++v)
    for (uint32_t i = 0; i < b2 * ch; ++i) dyp[v * s.y_ld + s.y_off + i] = dy[v * b2 * ch + i];
  rt::Buffer X(ctx, xp.size() * 4, "x"), Y(ctx, size_t(batch) * s.y_ld * 4, "y"), Arg(ctx, want_arg.size() * 4, "arg"),
      DY(ctx, dyp.size() * 4, "dy"), DX(ctx, xp.size() * 4, "dx"), Counts(ctx, rows * 4, "counts");
  X.upload(std::span<const float>(xp));
  DY.upload(std::span<const float>(dyp));
  DX.upload(std::span<const float>(random_vector<float>(xp.size(), seed + 2)));  // stale data: must be cleared
  net::SppPool pool(ctx);
  rt::Recording rec(ctx);
  rec.fill(Counts, 0);
  pool.forward(rec, s, X, Y, Arg);
  rec.barrier();
  pool.backward(rec, s, DY, Arg, DX);
  pool.contributions(rec, s, Arg, Counts);
  rec.run();

  std::vector<float> y(size_t(batch) * s.y_ld), dx(xp.size());
  std::vector<int32_t> arg(want_arg.size()), counts(rows);
  Y.download(std::span<float>(y));
  Arg.download(std::span<int32_t>(arg));
  DX.download(std::span<float>(dx));
  Counts.download(std::span<int32_t>(counts));
  for (uint32_t v = 0; v < batch; ++v)
    for (uint32_t i = 0; i < b2 * ch; ++i) {
      const float want = want_y[v * b2 * ch + i];
      ASSERT_NEAR(y[v * s.y_ld + s.y_off + i], want, mean ? 1e-6f * (1 + std::fabs(want)) : 0.f) << v << " " << i;
    }
  EXPECT_EQ(arg, want_arg);
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < ch; ++c) ASSERT_EQ(dx[r * ld + c], want_dx[r * ch + c]) << r << " " << c;
  EXPECT_EQ(counts, want_counts);
}

TEST_F(SppPoolKernels, EveryLevelMatchesTwin) {
  for (uint32_t level : {0u, 1u, 2u}) {
    check_level(ctx, 3, 8, 12, level, false, 10 + level);
    check_level(ctx, 2, 16, 7, level, false, 20 + level);  // ch not a multiple of 4: padded rows
  }
}

TEST_F(SppPoolKernels, TiesGoToTheLowestRowLikeTheTwin) {
  for (uint32_t level : {0u, 1u, 2u}) check_level(ctx, 2, 8, 5, level, true, 30 + level);
}

// A compacted map (empty-cell skipping): forward values and winners exactly as the twin, the scattered rows
// exactly, the shared row's sum in the twin's order.
void check_compacted(rt::Context& ctx, uint32_t batch, uint32_t grid, uint32_t ch, uint32_t level, double empty,
                     uint32_t seed, bool mean = false) {
  const uint32_t ld = (ch + 3) / 4 * 4, cells = batch * grid * grid, b2 = 1u << (2 * level);
  auto m = compacted_map<float>(cells, ch, empty, 5, seed, /*values=*/5);
  const uint32_t units = batch * b2 * ch;
  std::vector<float> want_y(units), dy = random_vector<float>(units, seed + 1);
  std::vector<int32_t> want_arg(units);
  net::reference::spp_pool_forward<float>(batch, grid, ch, level, m.compact.data(), want_y.data(), want_arg.data(),
                                          m.cell_row.data(), mean);
  std::vector<float> want_dx(m.rows * ch);
  net::reference::spp_pool_backward<float>(batch, grid, ch, level, dy.data(), want_arg.data(), want_dx.data(),
                                           m.cell_row.data(), m.rows, mean);

  net::SppLevelShape s{batch, grid, ch, ld, level, 0, 0, 0, uint32_t(m.rows)};
  s.mean = mean;
  auto xp = padded(m.compact, m.rows, ch, ld);
  rt::Buffer X(ctx, xp.size() * 4, "x"), Y(ctx, units * 4, "y"), Arg(ctx, units * 4, "arg"), DY(ctx, units * 4, "dy"),
      DX(ctx, xp.size() * 4, "dx"), Rows(ctx, cells * 4, "cell rows");
  X.upload(std::span<const float>(xp));
  DY.upload(std::span<const float>(dy));
  Rows.upload(std::span<const int32_t>(m.cell_row));
  DX.upload(std::span<const float>(random_vector<float>(xp.size(), seed + 2)));  // stale data: must be cleared
  net::SppPool pool(ctx);
  rt::Recording rec(ctx);
  pool.forward(rec, s, X, Y, Arg, &Rows);
  rec.barrier();
  pool.backward(rec, s, DY, Arg, DX, &Rows);
  rec.run();

  std::vector<float> y(units), dx(xp.size());
  std::vector<int32_t> arg(units);
  Y.download(std::span<float>(y));
  Arg.download(std::span<int32_t>(arg));
  DX.download(std::span<float>(dx));
  for (uint32_t i = 0; i < units; ++i) ASSERT_NEAR(y[i], want_y[i], mean ? 1e-6f * (1 + std::fabs(want_y[i])) : 0.f) << i;
  EXPECT_EQ(arg, want_arg);
  for (uint32_t c = 0; c < ch; ++c) ASSERT_NEAR(dx[c], want_dx[c], 1e-5f * (1 + std::fabs(want_dx[c]))) << c;
  for (size_t r = 1; r < m.rows; ++r)
    for (uint32_t c = 0; c < ch; ++c) ASSERT_EQ(dx[r * ld + c], want_dx[r * ch + c]) << r << " " << c;
}

TEST_F(SppPoolKernels, CompactedMapMatchesTwin) {
  for (uint32_t level : {0u, 1u, 2u}) {
    check_compacted(ctx, 3, 8, 12, level, 0.5, 60 + level);
    check_compacted(ctx, 2, 16, 7, level, 0.9, 70 + level);  // mostly empty: the shared row wins often
    check_compacted(ctx, 2, 8, 4, level, 0.0, 80 + level);   // nothing empty: row 0 is read by no cell
  }
}

// Mean bins: each bin's mean, the gradient spread evenly over its cells; the winners (the contribution maps'
// counts) still the largest cells.
TEST_F(SppPoolKernels, MeanBinsMatchTwin) {
  for (uint32_t level : {0u, 1u, 2u}) {
    check_level(ctx, 3, 8, 12, level, false, 110 + level, true);
    check_level(ctx, 2, 16, 7, level, false, 120 + level, true);
    check_compacted(ctx, 3, 8, 12, level, 0.5, 130 + level, true);
    check_compacted(ctx, 2, 16, 7, level, 0.9, 140 + level, true);
  }
}

TEST_F(SppPoolKernels, RejectsShapesThatDoNotSplit) {
  net::SppPool pool(ctx);
  rt::Buffer any(ctx, 1 << 16, "any");
  rt::Recording rec(ctx);
  EXPECT_THROW(pool.forward(rec, {1, 6, 4, 4, 2, 0, 0}, any, any, any), std::invalid_argument);  // 6 ∤ 4 bins
  EXPECT_THROW(pool.forward(rec, {1, 8, 4, 6, 1, 0, 0}, any, any, any), std::invalid_argument);  // ld not ×4
}

}  // namespace
}  // namespace sppnet::test
