// shaders/gemm.comp against its Eigen twin (net/reference/gemm.h, in double) on fresh random inputs: every layout,
// every epilogue, shapes of 1, primes, non-multiples of every tile, padded leading dimensions with garbage in the
// padding (and Inf/NaN there: it must never reach C), offsets, and real SPP-Net shapes. Relative error ≤ 1e-5 in
// float32.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>

#include "net/gemm.h"
#include "net/reference/gemm.h"
#include "tests/support/random.h"
#include "tests/support/vulkan_test.h"

namespace sppnet::test {
namespace {

using net::GemmDims;
using net::GemmEpilogue;
using net::GemmOp;
using net::GemmTile;

struct GemmCase {
  GemmOp op;
  uint32_t m, n, k;
  uint32_t pad = 0;     // extra floats in every leading dimension (filled with garbage)
  uint32_t offset = 0;  // floats before each operand (multiple of 4)
};

std::string case_name(const GemmCase& c) {
  return std::string(net::gemm_op_name(c.op)) + "_" + std::to_string(c.m) + "x" + std::to_string(c.n) + "x" +
         std::to_string(c.k) + (c.pad ? "_pad" + std::to_string(c.pad) : "") +
         (c.offset ? "_off" + std::to_string(c.offset) : "");
}

// Fills every element of an operand that is not in its rows × cols matrix (the offset before it, the padding of
// each leading dimension, the tail after it) with +Inf and NaN in turn: values the kernel must never multiply in.
void poison_outside(std::vector<float>& v, uint64_t offset, uint64_t ld, uint64_t rows, uint64_t cols) {
  for (size_t i = 0; i < v.size(); ++i) {
    const uint64_t rel = i - offset;
    const bool inside = i >= offset && rel / ld < rows && rel % ld < cols;
    if (!inside) v[i] = i % 2 ? std::numeric_limits<float>::infinity() : std::numeric_limits<float>::quiet_NaN();
  }
}

// Runs the kernel and the double twin; returns max|Δ| / max|C|. With `poison_padding`, A's and B's padding holds
// Inf/NaN (and the twin never reads it).
double run_case(rt::Context& ctx, const GemmCase& c, GemmEpilogue e, const std::optional<GemmTile>& tile,
                uint32_t seed, bool poison_padding = false) {
  GemmDims d;
  d.m = c.m, d.n = c.n, d.k = c.k;
  d = d.resolved(c.op, 4);
  d.lda += c.pad, d.ldb += c.pad, d.ldc += c.pad;
  d.a_off = d.b_off = d.c_off = d.bias_off = c.offset;
  d.scale_off = c.offset + d.n + 3, d.shift_off = c.offset;  // shift before scale: any order works
  auto a = random_vector<float>(d.a_extent(c.op), seed), b = random_vector<float>(d.b_extent(c.op), seed + 1),
       out = random_vector<float>(d.c_extent(), seed + 2), bias = random_vector<float>(c.offset + d.n, seed + 3),
       affine = random_vector<float>(d.scale_off + d.n, seed + 4);
  if (poison_padding) {
    const bool a_is_mk = c.op != GemmOp::TN, b_is_kn = c.op != GemmOp::NT;
    poison_outside(a, d.a_off, d.lda, a_is_mk ? d.m : d.k, a_is_mk ? d.k : d.m);
    poison_outside(b, d.b_off, d.ldb, b_is_kn ? d.k : d.n, b_is_kn ? d.n : d.k);
  }

  std::vector<double> ad(a.begin(), a.end()), bd(b.begin(), b.end()), want(out.begin(), out.end()),
      biasd(bias.begin(), bias.end()), affined(affine.begin(), affine.end());
  net::reference::gemm<double>(c.op, d, ad.data(), bd.data(), want.data(), biasd.data(), e, affined.data());

  rt::Buffer A(ctx, a.size() * 4, "A"), B(ctx, b.size() * 4, "B"), C(ctx, out.size() * 4, "C"),
      Bias(ctx, bias.size() * 4, "bias"), Affine(ctx, affine.size() * 4, "affine");
  Affine.upload(std::span<const float>(affine));
  A.upload(std::span<const float>(a));
  B.upload(std::span<const float>(b));
  C.upload(std::span<const float>(out));
  Bias.upload(std::span<const float>(bias));
  net::Gemm gemm(ctx);
  rt::Recording rec(ctx);
  if (tile)
    gemm.record(rec, c.op, d, A, B, C, e.bias ? &Bias : nullptr, e, *tile, {}, e.affine ? &Affine : nullptr);
  else
    gemm.record(rec, c.op, d, A, B, C, e.bias ? &Bias : nullptr, e, {}, e.affine ? &Affine : nullptr);
  rec.run();
  std::vector<float> got(out.size());
  C.download(std::span<float>(got));

  double num = 0, den = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    uint64_t rel = i >= d.c_off ? i - d.c_off : 0;
    bool inside = i >= d.c_off && rel / d.ldc < d.m && rel % d.ldc < d.n;
    if (!inside) {
      // Outside the product, C must be untouched.
      EXPECT_EQ(got[i], out[i]) << "wrote outside C at " << i;
      continue;
    }
    if (!std::isfinite(got[i])) return std::numeric_limits<double>::infinity();  // max() would skip a NaN
    num = std::max(num, std::fabs(got[i] - want[i]));
    den = std::max(den, std::fabs(want[i]));
  }
  return den > 0 ? num / den : num;
}

class GemmShapes : public VulkanTest, public ::testing::WithParamInterface<GemmCase> {};

TEST_P(GemmShapes, MatchesTwinForEveryEpilogue) {
  const GemmCase& c = GetParam();
  uint32_t seed = 11;
  for (GemmEpilogue e : {GemmEpilogue{}, GemmEpilogue{true, false, false}, GemmEpilogue{false, true, false},
                         GemmEpilogue{true, true, true}, GemmEpilogue{true, false, true, true}}) {
    double err = run_case(ctx, c, e, std::nullopt, seed += 10);
    EXPECT_LE(err, 1e-5) << "bias " << e.bias << " accumulate " << e.accumulate << " relu " << e.relu << " affine "
                         << e.affine;
  }
}

std::vector<GemmCase> shapes() {
  std::vector<GemmCase> v;
  for (GemmOp op : {GemmOp::NN, GemmOp::NT, GemmOp::TN}) {
    for (auto [m, n, k] : {std::tuple{1u, 1u, 1u}, {2u, 3u, 5u}, {7u, 13u, 29u}, {97u, 61u, 131u},
                           {64u, 64u, 64u}, {33u, 17u, 9u}, {300u, 40u, 1024u}})
      v.push_back({op, m, n, k});
    v.push_back({op, 37u, 23u, 19u, 8u, 12u});  // padded, offset
    v.push_back({op, 5u, 9u, 3u, 4u, 4u});
  }
  // Real SPP-Net products at a small batch (grid 16, 2 views = 512 cells).
  v.push_back({GemmOp::NT, 512, 128, 133});     // conv0/1 forward
  v.push_back({GemmOp::NN, 512, 256, 512});     // conv0/4 backward-data
  v.push_back({GemmOp::TN, 512, 256, 512});     // conv0/4 backward-weights
  v.push_back({GemmOp::TN, 32, 64, 512});       // conv2/4 backward-weights
  v.push_back({GemmOp::NT, 300, 1024, 1536});   // fc6 forward at batch 300
  v.push_back({GemmOp::NT, 512, 96, 133});      // the three first convolutions as one, forward (width 1/16)
  v.push_back({GemmOp::TN, 96, 133, 512});      // … and their weight gradient
  // conv1/2 backward-data into columns 32-63 of the first convolutions' 96-wide gradient map, and its weight
  // gradient from those columns of their output: an operand that is some columns of a wider map.
  v.push_back({GemmOp::NN, 512, 32, 32, 64, 32});
  v.push_back({GemmOp::TN, 32, 32, 512, 64, 32});
  return v;
}

INSTANTIATE_TEST_SUITE_P(All, GemmShapes, ::testing::ValuesIn(shapes()),
                         [](const auto& info) { return case_name(info.param); });

using GemmTiles = VulkanTest;

TEST_F(GemmTiles, EveryTileGivesTheSameProduct) {
  // The tiles a GPU or a tuning sweep may choose, on shapes that leave ragged edges for each.
  for (GemmTile t : {GemmTile{8, 1, 4, 1}, GemmTile{8, 1, 8, 2}, GemmTile{4, 2, 4, 4}, GemmTile{16, 16, 4, 1},
                     GemmTile{8, 8, 8, 1}, GemmTile{8, 2, 4, 2, 4}, GemmTile{8, 1, 4, 1, 1}, GemmTile{8, 2, 16, 2, 2},
                     GemmTile{8, 2, 16, 3}, GemmTile{8, 1, 16, 3, 4}})
    for (GemmOp op : {GemmOp::NN, GemmOp::NT, GemmOp::TN})
      EXPECT_LE(run_case(ctx, {op, 45, 71, 38}, {true, true, true}, t, 5), 1e-5) << t.str() << " " << net::gemm_op_name(op);
}

TEST_F(GemmTiles, InfAndNaNInThePaddingNeverReachC) {
  // K's tail inside a vec4 (k % 4 ≠ 0) is where A and B are read past the matrix: both must be masked, since
  // 0 · Inf is NaN. Padded leading dimensions and offsets put garbage beside rows and columns too.
  for (GemmOp op : {GemmOp::NN, GemmOp::NT, GemmOp::TN})
    for (auto [m, n, k, pad] : {std::tuple{5u, 9u, 3u, 4u}, {37u, 23u, 19u, 8u}, {8u, 8u, 1u, 0u}, {13u, 6u, 30u, 4u}})
      EXPECT_LE(run_case(ctx, {op, m, n, k, pad, 8u}, {true, true, true}, std::nullopt, 7, /*poison_padding=*/true),
                1e-5)
          << net::gemm_op_name(op) << " " << m << "x" << n << "x" << k << " pad " << pad;
}

TEST_F(GemmTiles, RejectsMisalignedOrTooSmallOperands) {
  net::Gemm gemm(ctx);
  rt::Buffer small(ctx, 64, "small"), big(ctx, 1 << 16, "big");
  rt::Recording rec(ctx);
  GemmDims d;
  d.m = d.n = d.k = 8;
  EXPECT_THROW(gemm.record(rec, GemmOp::NN, d, small, big, big), std::invalid_argument);  // A too small
  GemmDims odd = d;
  odd.lda = 9;
  EXPECT_THROW(gemm.record(rec, GemmOp::NN, odd, big, big, big), std::invalid_argument);  // lda not ×4
  EXPECT_THROW(gemm.record(rec, GemmOp::NN, d, big, big, big, nullptr, {true, false, false}), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test
