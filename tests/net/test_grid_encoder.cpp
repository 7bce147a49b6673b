// net/grid_encoder.h: the exact cell vector, binning at the borders, the uniform per-seed choice, and the batch
// layout. Every expectation is derived here from the documented contract, not from the encoder's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "net/grid_encoder.h"

namespace sppnet::test {
namespace {

using net::GridEncoding;
using net::GridInput;
using synth::Keypoint;

Keypoint keypoint(double x, double y, double scale = 2.0, double orientation = 0.3, uint8_t fill = 7) {
  Keypoint k;
  k.x = x;
  k.y = y;
  k.scale = scale;
  k.orientation = orientation;
  k.descriptor.fill(fill);
  return k;
}

// Random keypoints over (slightly beyond) the image, with random descriptors and geometry.
std::vector<Keypoint> random_keypoints(size_t n, int width, int height, uint32_t seed, double margin = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-margin, width + margin), uy(-margin, height + margin);
  std::uniform_real_distribution<double> us(0.0, 30.0), uo(-std::numbers::pi, std::numbers::pi);
  std::uniform_int_distribution<int> ud(0, 255);
  std::vector<Keypoint> kps(n);
  for (Keypoint& k : kps) {
    k.x = ux(rng);
    k.y = uy(rng);
    k.scale = us(rng);
    k.orientation = uo(rng);
    for (uint8_t& d : k.descriptor) d = uint8_t(ud(rng));
  }
  return kps;
}

// The cell of (x, y) by the header's formula, or -1 off the image.
int expected_cell(double x, double y, int width, int height, uint32_t grid) {
  if (!(x >= 0 && x <= width && y >= 0 && y <= height)) return -1;
  const int g = int(grid);
  const int cx = std::clamp(int(std::floor(x * g / width)), 0, g - 1);
  const int cy = std::clamp(int(std::floor(y * g / height)), 0, g - 1);
  return cy * g + cx;
}

// The whole row of a cell holding `k`, from the contract.
std::array<float, net::kEncodedLd> expected_row(const Keypoint& k, int width, int height, uint32_t grid) {
  std::array<float, net::kEncodedLd> row{};
  for (int d = 0; d < 128; ++d) row[d] = float(k.descriptor[d]) / 255.0f;
  const double cell_w = double(width) / grid, cell_h = double(height) / grid;
  const int cell = expected_cell(k.x, k.y, width, height, grid);
  const int cx = cell % int(grid), cy = cell / int(grid);
  row[128] = std::min(float((k.x - cx * cell_w) / cell_w), std::nextafter(1.0f, 0.0f));
  row[129] = std::min(float((k.y - cy * cell_h) / cell_h), std::nextafter(1.0f, 0.0f));
  row[130] = float(std::sin(k.orientation));
  row[131] = float(std::cos(k.orientation));
  row[132] = float(std::log(1.0 + k.scale));
  return row;
}

const float* row_of(const GridEncoding& e, size_t cell) { return e.cells.data() + cell * e.ld; }

bool row_is_zero(const GridEncoding& e, size_t cell) {
  for (uint32_t c = 0; c < e.ld; ++c)
    if (row_of(e, cell)[c] != 0.0f) return false;
  return true;
}

// Every row agrees with the contract for the keypoint it names (positions to a float rounding of the two
// formulas, transcendentals to 4 ulps); empty rows and all padding are exactly zero.
void expect_consistent(const GridEncoding& e, const std::vector<Keypoint>& kps, int width, int height) {
  ASSERT_EQ(e.ld, net::kEncodedLd);
  ASSERT_EQ(e.cells.size(), size_t(e.grid) * e.grid * e.ld);
  ASSERT_EQ(e.keypoint.size(), size_t(e.grid) * e.grid);
  uint32_t filled = 0;
  for (size_t cell = 0; cell < e.keypoint.size(); ++cell) {
    const int32_t i = e.keypoint[cell];
    if (i < 0) {
      EXPECT_EQ(i, -1);
      EXPECT_TRUE(row_is_zero(e, cell)) << "empty cell " << cell;
      continue;
    }
    ++filled;
    ASSERT_LT(size_t(i), kps.size());
    EXPECT_EQ(expected_cell(kps[i].x, kps[i].y, width, height, e.grid), int(cell)) << "keypoint " << i;
    const auto want = expected_row(kps[i], width, height, e.grid);
    const float* got = row_of(e, cell);
    for (uint32_t c = 0; c < e.ld; ++c) {
      if (c == net::kChCellX || c == net::kChCellY)
        EXPECT_NEAR(got[c], want[c], 1e-6) << "cell " << cell << " channel " << c;
      else if (c >= net::kChSin && c <= net::kChLogScale)  // libm may round the last bit either way
        EXPECT_FLOAT_EQ(got[c], want[c]) << "cell " << cell << " channel " << c;
      else
        EXPECT_EQ(got[c], want[c]) << "cell " << cell << " channel " << c;
    }
  }
  EXPECT_EQ(e.filled, filled);
}

TEST(GridEncoderLayout, Constants) {
  EXPECT_EQ(net::kEncodedLd, 136u);
  EXPECT_EQ(net::kEncodedLd % 4, 0u);
  EXPECT_EQ(net::kChLogScale + 1, uint32_t(net::kInputChannels));
}

TEST(GridEncoderValues, OneKeypointEveryChannel) {
  // 640×480 on 16×16: cells of 40×30 px. (123, 47) is in column 3 (x from 120), row 1 (y from 30).
  Keypoint k;
  k.x = 123.0;
  k.y = 47.0;
  k.scale = 2.5;
  k.orientation = 0.7;
  for (int d = 0; d < 128; ++d) k.descriptor[d] = uint8_t((d * 37 + 11) % 256);
  k.descriptor[5] = 0;
  k.descriptor[6] = 255;

  const GridEncoding e = net::encode_grid({k}, 640, 480, 16, 99);
  ASSERT_EQ(e.grid, 16u);
  ASSERT_EQ(e.ld, 136u);
  ASSERT_EQ(e.cells.size(), 256u * 136u);
  ASSERT_EQ(e.keypoint.size(), 256u);
  EXPECT_EQ(e.filled, 1u);

  const size_t cell = 1 * 16 + 3;
  const float* row = row_of(e, cell);
  for (int d = 0; d < 128; ++d) EXPECT_EQ(row[d], float(k.descriptor[d]) / 255.0f) << "descriptor " << d;
  EXPECT_EQ(row[5], 0.0f);
  EXPECT_EQ(row[6], 1.0f);
  EXPECT_FLOAT_EQ(row[128], 3.0f / 40.0f);    // (123 − 120) / 40
  EXPECT_FLOAT_EQ(row[129], 17.0f / 30.0f);   // (47 − 30) / 30
  EXPECT_EQ(row[130], float(std::sin(0.7)));
  EXPECT_EQ(row[131], float(std::cos(0.7)));
  EXPECT_EQ(row[132], float(std::log(3.5)));
  for (uint32_t c = 133; c < 136; ++c) EXPECT_EQ(row[c], 0.0f) << "padding " << c;

  for (size_t c = 0; c < 256; ++c) {
    EXPECT_EQ(e.keypoint[c], c == cell ? 0 : -1) << "cell " << c;
    if (c != cell) {
      EXPECT_TRUE(row_is_zero(e, c)) << "cell " << c;
    }
  }
}

TEST(GridEncoderValues, ZeroScaleAndZeroOrientation) {
  // Imported SfM keypoints: scale 0, orientation 0, descriptor zeros → log(1) = 0, sin 0, cos 1.
  Keypoint k;
  k.x = 10;
  k.y = 10;
  const GridEncoding e = net::encode_grid({k}, 100, 100, 4, 1);
  const float* row = row_of(e, 0);
  for (int d = 0; d < 128; ++d) EXPECT_EQ(row[d], 0.0f);
  EXPECT_EQ(row[130], 0.0f);
  EXPECT_EQ(row[131], 1.0f);
  EXPECT_EQ(row[132], 0.0f);
}

TEST(GridEncoderValues, EmptyCellsAndPaddingAreZero) {
  const int w = 640, h = 480;
  const auto kps = random_keypoints(60, w, h, 5);
  const GridEncoding e = net::encode_grid(kps, w, h, 16, 3);
  ASSERT_GT(e.filled, 0u);
  ASSERT_LT(e.filled, 256u);  // some cells must stay empty for the test to mean something
  for (size_t cell = 0; cell < 256; ++cell)
    for (uint32_t c = 133; c < e.ld; ++c) EXPECT_EQ(row_of(e, cell)[c], 0.0f);
  expect_consistent(e, kps, w, h);

  const GridEncoding none = net::encode_grid({}, w, h, 16, 3);
  EXPECT_EQ(none.filled, 0u);
  for (size_t cell = 0; cell < 256; ++cell) {
    EXPECT_EQ(none.keypoint[cell], -1);
    EXPECT_TRUE(row_is_zero(none, cell));
  }
}

TEST(GridEncoderBinning, OutsideTheImageIgnored) {
  const int w = 320, h = 240;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Keypoint> outside = {
      keypoint(-1e-9, 10), keypoint(w + 1e-9, 10), keypoint(10, -0.5), keypoint(10, h + 1e-6),
      keypoint(-5, -5),    keypoint(1e9, 1e9),     keypoint(nan, 10),  keypoint(10, nan),
  };
  const GridEncoding e = net::encode_grid(outside, w, h, 8, 11);
  EXPECT_EQ(e.filled, 0u);
  for (size_t cell = 0; cell < 64; ++cell) {
    EXPECT_EQ(e.keypoint[cell], -1);
    EXPECT_TRUE(row_is_zero(e, cell));
  }

  // Mixed in with one inside keypoint: it alone is encoded, under its own index in the list.
  std::vector<Keypoint> mixed = outside;
  mixed.insert(mixed.begin() + 3, keypoint(100, 100));
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const GridEncoding m = net::encode_grid(mixed, w, h, 8, seed);
    EXPECT_EQ(m.filled, 1u);
    const int cell = expected_cell(100, 100, w, h, 8);
    EXPECT_EQ(m.keypoint[cell], 3);
    expect_consistent(m, mixed, w, h);
  }
}

TEST(GridEncoderBinning, BordersAndCorners) {
  const int w = 640, h = 480;
  const uint32_t g = 16;
  const float below_one = std::nextafter(1.0f, 0.0f);
  struct Case {
    double x, y;
    int cx, cy;
    float fx, fy;
  };
  const std::vector<Case> cases = {
      {0, 0, 0, 0, 0.0f, 0.0f},                     // top-left corner of the image
      {w, h, 15, 15, below_one, below_one},         // bottom-right corner: last cell, position just below 1
      {w, 0, 15, 0, below_one, 0.0f},               // top-right
      {0, h, 0, 15, 0.0f, below_one},               // bottom-left
      {40, 30, 1, 1, 0.0f, 0.0f},                   // a cell's top-left corner belongs to that cell
      {40 - 1e-9, 30 - 1e-9, 0, 0, below_one, below_one},  // just before it: the previous cell, position < 1
  };
  for (const Case& c : cases) {
    const GridEncoding e = net::encode_grid({keypoint(c.x, c.y)}, w, h, g, 0);
    const size_t cell = size_t(c.cy) * g + c.cx;
    ASSERT_EQ(e.filled, 1u) << c.x << "," << c.y;
    EXPECT_EQ(e.keypoint[cell], 0) << c.x << "," << c.y;
    EXPECT_EQ(row_of(e, cell)[128], c.fx) << c.x << "," << c.y;
    EXPECT_EQ(row_of(e, cell)[129], c.fy) << c.x << "," << c.y;
  }
}

TEST(GridEncoderBinning, SizesNotDivisibleByTheGrid) {
  // Non-integer cell sizes (641/16, 479/16, 1000/32): every keypoint lands where floor(x·grid/width) says, with its
  // in-cell position in [0, 1).
  for (auto [w, h, g] : {std::array<int, 3>{641, 479, 16}, {1000, 750, 32}, {7, 5, 3}}) {
    const auto kps = random_keypoints(3000, w, h, uint32_t(w + h + g));
    const GridEncoding e = net::encode_grid(kps, w, h, uint32_t(g), 17);
    expect_consistent(e, kps, w, h);
    for (size_t cell = 0; cell < e.keypoint.size(); ++cell) {
      if (e.keypoint[cell] < 0) continue;
      for (uint32_t c : {net::kChCellX, net::kChCellY}) {
        EXPECT_GE(row_of(e, cell)[c], 0.0f);
        EXPECT_LT(row_of(e, cell)[c], 1.0f);
      }
    }
  }
}

TEST(GridEncoderRandom, SplitMix64ReferenceStream) {
  // The published SplitMix64 outputs for seed 1234567: the stream, and so every encoding, is the same everywhere.
  net::SplitMix64 rng{1234567};
  for (uint64_t want : {6457827717110365317ull, 3203168211198807973ull, 9817491932198370423ull,
                        4593380528125082431ull, 16408922859458223821ull})
    EXPECT_EQ(rng.next(), want);
}

TEST(GridEncoderRandom, BelowIsInRangeAndUniform) {
  net::SplitMix64 rng{42};
  for (uint32_t n : {1u, 2u, 3u, 7u, 1000u}) {
    std::vector<int> count(n, 0);
    const int draws = 20000 * int(std::min(n, 7u));
    for (int i = 0; i < draws; ++i) {
      const uint32_t v = rng.below(n);
      ASSERT_LT(v, n);
      ++count[v];
    }
    if (n > 7) continue;  // too many values for a tight frequency check; the range check above still ran
    for (uint32_t v = 0; v < n; ++v) EXPECT_NEAR(double(count[v]) / draws, 1.0 / n, 0.01) << n << ": " << v;
  }
}

TEST(GridEncoderRandom, UniformChoiceInACell) {
  // Three keypoints in one cell (plus a lone one elsewhere that must never move): each is chosen ≈ 1/3 of the time.
  const std::vector<Keypoint> kps = {keypoint(5, 5, 1, 0, 1), keypoint(60, 60), keypoint(6, 7, 1, 0, 2),
                                     keypoint(9, 1, 1, 0, 3)};
  const int n = 30000;
  std::array<int, 4> chosen{};
  for (uint64_t seed = 0; seed < uint64_t(n); ++seed) {
    const GridEncoding e = net::encode_grid(kps, 100, 100, 4, seed);
    ASSERT_EQ(e.filled, 2u);
    ASSERT_EQ(e.keypoint[2 * 4 + 2], 1);
    const int32_t i = e.keypoint[0];
    ASSERT_TRUE(i == 0 || i == 2 || i == 3) << i;
    ++chosen[size_t(i)];
    // The row is the chosen keypoint's (its descriptor fill marks it).
    ASSERT_EQ(row_of(e, 0)[0], float(kps[size_t(i)].descriptor[0]) / 255.0f);
  }
  for (int i : {0, 2, 3}) EXPECT_NEAR(double(chosen[size_t(i)]) / n, 1.0 / 3.0, 0.02) << "keypoint " << i;
}

TEST(GridEncoderRandom, DeterministicPerSeedAndSeedsDiffer) {
  const int w = 640, h = 480;
  const auto kps = random_keypoints(2000, w, h, 21, 10.0);
  const GridEncoding a = net::encode_grid(kps, w, h, 16, 12345);
  const GridEncoding b = net::encode_grid(kps, w, h, 16, 12345);
  EXPECT_EQ(a.keypoint, b.keypoint);
  EXPECT_EQ(a.cells, b.cells);  // bit for bit
  EXPECT_EQ(a.filled, b.filled);
  expect_consistent(a, kps, w, h);

  // ~8 keypoints per cell: any other seed changes many choices, never which cells are filled.
  for (uint64_t seed : {0ull, 1ull, 12346ull, ~0ull}) {
    const GridEncoding c = net::encode_grid(kps, w, h, 16, seed);
    EXPECT_EQ(c.filled, a.filled);
    int differ = 0;
    for (size_t cell = 0; cell < a.keypoint.size(); ++cell) {
      EXPECT_EQ(c.keypoint[cell] < 0, a.keypoint[cell] < 0);
      differ += c.keypoint[cell] != a.keypoint[cell];
    }
    EXPECT_GT(differ, 100) << "seed " << seed;
  }
}

TEST(GridEncoderCount, FilledIsTheNumberOfOccupiedCells) {
  for (uint32_t g : {1u, 4u, 16u, 32u}) {
    for (size_t n : {size_t(0), size_t(1), size_t(50), size_t(5000)}) {
      const int w = 800, h = 600;
      const auto kps = random_keypoints(n, w, h, uint32_t(n + g), 20.0);
      std::set<int> occupied;
      for (const Keypoint& k : kps)
        if (int c = expected_cell(k.x, k.y, w, h, g); c >= 0) occupied.insert(c);
      const GridEncoding e = net::encode_grid(kps, w, h, g, 7);
      EXPECT_EQ(e.filled, occupied.size()) << "grid " << g << ", " << n << " keypoints";
      for (size_t cell = 0; cell < e.keypoint.size(); ++cell)
        EXPECT_EQ(e.keypoint[cell] >= 0, occupied.count(int(cell)) == 1) << "cell " << cell;
    }
  }
}

TEST(GridEncoderBatch, EqualsPerViewEncodingsStacked) {
  const uint32_t g = 16, cells = g * g, ld = net::kEncodedLd;
  const std::vector<std::vector<Keypoint>> kps = {random_keypoints(900, 640, 480, 1, 5.0), {},
                                                  random_keypoints(40, 1024, 768, 2),
                                                  random_keypoints(3000, 320, 240, 3)};
  const std::vector<std::array<int, 2>> sizes = {{640, 480}, {640, 480}, {1024, 768}, {320, 240}};
  const std::vector<uint64_t> seeds = {10, 11, 12, 10};
  std::vector<GridInput> inputs;
  for (size_t v = 0; v < kps.size(); ++v) inputs.push_back({&kps[v], sizes[v][0], sizes[v][1]});

  // A dirty buffer, as a reused upload buffer would be: the encoder must overwrite every element.
  std::vector<float> out(kps.size() * cells * ld, std::numeric_limits<float>::quiet_NaN());
  std::vector<int32_t> chosen(kps.size() * cells, 12345);
  const uint64_t filled = net::encode_batch(inputs, g, seeds, out.data(), chosen.data());

  uint64_t want_filled = 0;
  for (size_t v = 0; v < kps.size(); ++v) {
    const GridEncoding e = net::encode_grid(kps[v], sizes[v][0], sizes[v][1], g, seeds[v]);
    want_filled += e.filled;
    EXPECT_TRUE(std::equal(e.cells.begin(), e.cells.end(), out.begin() + v * cells * ld)) << "view " << v;
    EXPECT_TRUE(std::equal(e.keypoint.begin(), e.keypoint.end(), chosen.begin() + v * cells)) << "view " << v;
  }
  EXPECT_EQ(filled, want_filled);

  // Without chosen indices: the same matrix.
  std::vector<float> out2(out.size(), -1.0f);
  EXPECT_EQ(net::encode_batch(inputs, g, seeds, out2.data(), nullptr), filled);
  EXPECT_EQ(out2, out);

  // From views: each binned on its intrinsics' size.
  std::vector<synth::View> views(kps.size());
  std::vector<const synth::View*> view_ptrs;
  for (size_t v = 0; v < kps.size(); ++v) {
    views[v].keypoints = kps[v];
    views[v].intrinsics.width = sizes[v][0];
    views[v].intrinsics.height = sizes[v][1];
    view_ptrs.push_back(&views[v]);
  }
  std::vector<float> out3(out.size(), 5.0f);
  std::vector<int32_t> chosen3(chosen.size(), 7);
  EXPECT_EQ(net::encode_batch(std::span<const synth::View* const>(view_ptrs), g, seeds, out3.data(), chosen3.data()),
            filled);
  EXPECT_EQ(out3, out);
  EXPECT_EQ(chosen3, chosen);
}

TEST(GridEncoderArgs, BadArgumentsThrow) {
  const std::vector<Keypoint> kps = {keypoint(1, 1)};
  EXPECT_THROW(net::encode_grid(kps, 640, 480, 0, 1), std::invalid_argument);
  EXPECT_THROW(net::encode_grid(kps, 0, 480, 16, 1), std::invalid_argument);
  EXPECT_THROW(net::encode_grid(kps, 640, -1, 16, 1), std::invalid_argument);

  const std::vector<GridInput> inputs = {{&kps, 640, 480}, {&kps, 640, 480}};
  const std::vector<uint64_t> one_seed = {1};
  std::vector<float> out(2 * 256 * net::kEncodedLd);
  EXPECT_THROW(net::encode_batch(inputs, 16, one_seed, out.data(), nullptr), std::invalid_argument);
  const std::vector<GridInput> missing = {{nullptr, 640, 480}};
  EXPECT_THROW(net::encode_batch(missing, 16, one_seed, out.data(), nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace sppnet::test

namespace sppnet::test {
namespace {

// The two passes the trainer runs around making descriptors: the choice reads positions only, and the rows written
// from it are encode_grid's.
TEST(GridEncoderPasses, ChooseThenWriteIsEncodeGridAndTheChoiceIgnoresDescriptors) {
  const int w = 640, h = 480;
  for (const uint32_t grid : {16u, 32u}) {
    const auto kps = random_keypoints(2500, w, h, 31 + grid);
    const GridEncoding whole = net::encode_grid(kps, w, h, grid, 77);
    std::vector<int32_t> chosen(size_t(grid) * grid);
    std::vector<uint32_t> seen;
    auto blank = kps;
    for (Keypoint& k : blank) k.descriptor.fill(0);
    EXPECT_EQ(net::choose_cells(blank, w, h, grid, 77, chosen.data(), seen), whole.filled);
    EXPECT_EQ(chosen, whole.keypoint);
    std::vector<float> rows(size_t(grid) * grid * net::kEncodedLd, -1.f);
    net::write_cells(kps, w, h, grid, chosen.data(), rows.data());
    EXPECT_EQ(rows, whole.cells);
  }
}

}  // namespace
}  // namespace sppnet::test
