#pragma once
// The grid encoder (paper §3, "Feature processing"): one view's sparse keypoints → a grid×grid array of
// kInputChannels-vectors, the network's input. This layout is the contract between the encoder, the network and
// the contribution maps, so it is spelled out exactly here.
//
// Binning. The width×height image (pixels, corner convention: x ∈ [0, width], y ∈ [0, height]) is split into
// grid×grid cells of cell_w = width/grid by cell_h = height/grid pixels. A keypoint at (x, y) falls in
//   cx = floor(x·grid/width), cy = floor(y·grid/height), each clamped to [0, grid−1],
// so keypoints on the right/bottom border (x = width, y = height) land in the last column/row. Keypoints with
// x ∉ [0, width] or y ∉ [0, height] (NaN included) are ignored.
//
// Collisions. When several keypoints share a cell, one is kept, chosen uniformly at random (reservoir sampling
// over the keypoints in their order in the list: the k-th one met replaces the current choice with probability
// 1/k). The random stream is SplitMix64 below, seeded with `rng_seed` and consumed only at collisions, in list
// order. It uses integer arithmetic only, so the same keypoints and seed give the same encoding, bit for bit, on
// every machine and compiler; a new seed per epoch draws a new choice.
//
// Cell vector (row r = cy·grid + cx of a grid²×ld matrix, channels-last, ld = kEncodedLd):
//   channel 0..127  descriptor[i] / 255                       ∈ [0, 1]
//   channel 128     (x − cx·cell_w) / cell_w                  ∈ [0, 1)   position inside the cell
//   channel 129     (y − cy·cell_h) / cell_h                  ∈ [0, 1)
//   channel 130     sin(orientation)
//   channel 131     cos(orientation)
//   channel 132     log(1 + max(scale, 0))                    (imported SfM keypoints carry scale 0 → 0)
//   channel 133..ld−1  0 (padding so each row starts 16-byte aligned for the vec4 kernels)
// The in-cell position is computed in double and kept strictly below 1 in float (a border keypoint, x = width,
// gets the largest float below 1). Empty cells are all-zero rows.
#include <cstdint>
#include <span>
#include <vector>

#include "net/model_config.h"
#include "synth/core/scene.h"

namespace sppnet::net {

constexpr uint32_t kEncodedLd = (kInputChannels + 3) / 4 * 4;  // 136
constexpr uint32_t kChDescriptor = 0;   // first of 128
constexpr uint32_t kChCellX = 128;
constexpr uint32_t kChCellY = 129;
constexpr uint32_t kChSin = 130;
constexpr uint32_t kChCos = 131;
constexpr uint32_t kChLogScale = 132;
static_assert(kChLogScale + 1 == uint32_t(kInputChannels), "encoding and model input width disagree");

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast and well mixed even for consecutive seeds, which is how the
// trainer derives per-view, per-epoch seeds. Public so tests can pin its stream.
struct SplitMix64 {
  uint64_t state = 0;

  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n), n > 0, exactly (multiply-shift with rejection of the biased low range, after Lemire).
  uint32_t below(uint32_t n) {
    uint64_t m = uint64_t(uint32_t(next() >> 32)) * n;
    if (uint32_t(m) < n) {
      const uint32_t threshold = uint32_t(-n) % n;  // 2^32 mod n
      while (uint32_t(m) < threshold) m = uint64_t(uint32_t(next() >> 32)) * n;
    }
    return uint32_t(m >> 32);
  }
};

struct GridEncoding {
  uint32_t grid = 16;
  uint32_t ld = kEncodedLd;          // row stride of the encoded rows: 133 rounded up to a multiple of 4
  std::vector<float> cells;          // grid·grid rows × ld, channels-last, row = cy·grid + cx; padding columns 0
  std::vector<int32_t> keypoint;     // per cell: index of the chosen keypoint in the view, -1 when empty
  uint32_t filled = 0;               // non-empty cells
};

// Encodes one view's keypoints on a grid×grid binning of the width×height image. When several keypoints fall in a
// cell one is chosen uniformly at random from `rng_seed` (so each epoch can draw a new choice); keypoints outside
// the image are ignored. Throws std::invalid_argument for grid = 0, a non-positive size or > 2^31−1 keypoints.
GridEncoding encode_grid(const std::vector<synth::Keypoint>& keypoints, int width, int height, uint32_t grid,
                         uint64_t rng_seed);

// The two passes of encode_grid for one view, for a caller that makes descriptors only for the keypoints kept
// (synthetic views, net/view_source.h): choose_cells picks each cell's keypoint from the positions alone (it reads
// only x and y) into `chosen` (grid² entries, -1 for an empty cell; `seen` is scratch) and returns the filled
// cells; write_cells writes the grid² × kEncodedLd rows of those choices, every element (zeros where empty).
uint32_t choose_cells(const std::vector<synth::Keypoint>& keypoints, int width, int height, uint32_t grid,
                      uint64_t rng_seed, int32_t* chosen, std::vector<uint32_t>& seen);
void write_cells(const std::vector<synth::Keypoint>& keypoints, int width, int height, uint32_t grid,
                 const int32_t* chosen, float* rows);

// One view of a batch: its keypoints and the image size they live in.
struct GridInput {
  const std::vector<synth::Keypoint>* keypoints = nullptr;
  int width = 0, height = 0;
};

// Encodes a batch into one (batch·grid·grid) × kEncodedLd matrix, view-major (view v's rows start at row
// v·grid²), exactly the per-view encodings stacked; e.g. straight into a mapped upload buffer. Every element of
// `out` is written (empty cells and padding as zeros), so a reused buffer needs no clearing. `chosen_out`
// (batch·grid² entries, may be null) receives the chosen keypoint index per cell, -1 when empty.
// seeds.size() must equal inputs.size(). Returns the total number of non-empty cells.
uint64_t encode_batch(std::span<const GridInput> inputs, uint32_t grid, std::span<const uint64_t> seeds, float* out,
                      int32_t* chosen_out);
// The same for views, each binned on its own intrinsics' width × height.
uint64_t encode_batch(std::span<const synth::View* const> views, uint32_t grid, std::span<const uint64_t> seeds,
                      float* out, int32_t* chosen_out);

}  // namespace sppnet::net
