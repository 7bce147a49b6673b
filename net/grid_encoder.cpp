#include "net/grid_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

void check_args(uint32_t grid, int width, int height, size_t keypoints) {
  if (grid == 0) throw std::invalid_argument("grid encoder: grid must be positive");
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("grid encoder: image size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (keypoints > size_t(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("grid encoder: too many keypoints for int32 indices");
}

// Cell index along one axis and the position inside it, or false when the coordinate is off the image.
bool bin(double v, int size, uint32_t grid, uint32_t& cell, float& frac) {
  if (!(v >= 0.0 && v <= double(size))) return false;  // also rejects NaN
  const double t = v * double(grid) / double(size);
  const double c = std::min(std::floor(t), double(grid - 1));
  cell = uint32_t(c);
  // t − c is in [0, 1] (1 only on the far border); rounding to float must not reach 1 either.
  frac = std::min(float(t - c), std::nextafter(1.0f, 0.0f));
  return true;
}

// Encodes one view into `rows` (grid² × kEncodedLd, fully overwritten) and `chosen` (grid²); `seen` is scratch of
// grid² entries. Returns the number of filled cells.
uint32_t encode_into(const std::vector<synth::Keypoint>& kps, int width, int height, uint32_t grid, uint64_t seed,
                     float* rows, int32_t* chosen, std::vector<uint32_t>& seen) {
  const uint32_t filled = choose_cells(kps, width, height, grid, seed, chosen, seen);
  write_cells(kps, width, height, grid, chosen, rows);
  return filled;
}

}  // namespace

uint32_t choose_cells(const std::vector<synth::Keypoint>& kps, int width, int height, uint32_t grid, uint64_t seed,
                      int32_t* chosen, std::vector<uint32_t>& seen) {
  check_args(grid, width, height, kps.size());
  const size_t cells = size_t(grid) * grid;
  seen.assign(cells, 0);
  std::fill(chosen, chosen + cells, -1);
  // Reservoir choice per cell. Positions are recomputed in write_cells rather than stored: cheap, and it keeps the
  // scratch to one counter per cell.
  SplitMix64 rng{seed};
  uint32_t filled = 0;
  for (size_t i = 0; i < kps.size(); ++i) {
    uint32_t cx, cy;
    float fx, fy;
    if (!bin(kps[i].x, width, grid, cx, fx) || !bin(kps[i].y, height, grid, cy, fy)) continue;
    const size_t cell = size_t(cy) * grid + cx;
    const uint32_t k = ++seen[cell];
    if (k == 1) {
      chosen[cell] = int32_t(i);
      ++filled;
    } else if (rng.below(k) == 0) {
      chosen[cell] = int32_t(i);
    }
  }
  return filled;
}

void write_cells(const std::vector<synth::Keypoint>& kps, int width, int height, uint32_t grid,
                 const int32_t* chosen, float* rows) {
  check_args(grid, width, height, kps.size());
  const size_t cells = size_t(grid) * grid;
  // Every row, zeros for empty cells and padding.
  std::fill(rows, rows + cells * kEncodedLd, 0.0f);
  for (size_t cell = 0; cell < cells; ++cell) {
    if (chosen[cell] < 0) continue;
    const synth::Keypoint& kp = kps[size_t(chosen[cell])];
    float* row = rows + cell * kEncodedLd;
    for (size_t d = 0; d < kp.descriptor.size(); ++d) row[kChDescriptor + d] = float(kp.descriptor[d]) / 255.0f;
    uint32_t cx, cy;
    bin(kp.x, width, grid, cx, row[kChCellX]);
    bin(kp.y, height, grid, cy, row[kChCellY]);
    row[kChSin] = float(std::sin(kp.orientation));
    row[kChCos] = float(std::cos(kp.orientation));
    row[kChLogScale] = float(std::log1p(std::max(kp.scale, 0.0)));
  }
}

GridEncoding encode_grid(const std::vector<synth::Keypoint>& keypoints, int width, int height, uint32_t grid,
                         uint64_t rng_seed) {
  check_args(grid, width, height, keypoints.size());
  GridEncoding e;
  e.grid = grid;
  e.ld = kEncodedLd;
  e.cells.resize(size_t(grid) * grid * kEncodedLd);
  e.keypoint.resize(size_t(grid) * grid);
  std::vector<uint32_t> seen;
  e.filled = encode_into(keypoints, width, height, grid, rng_seed, e.cells.data(), e.keypoint.data(), seen);
  return e;
}

uint64_t encode_batch(std::span<const GridInput> inputs, uint32_t grid, std::span<const uint64_t> seeds, float* out,
                      int32_t* chosen_out) {
  if (seeds.size() != inputs.size())
    throw std::invalid_argument("grid encoder: " + std::to_string(seeds.size()) + " seeds for " +
                                std::to_string(inputs.size()) + " views");
  if (grid == 0) throw std::invalid_argument("grid encoder: grid must be positive");
  const size_t cells = size_t(grid) * grid;
  std::vector<uint32_t> seen;
  std::vector<int32_t> scratch_chosen(chosen_out ? 0 : cells);  // when the caller does not want the indices
  uint64_t filled = 0;
  for (size_t v = 0; v < inputs.size(); ++v) {
    if (!inputs[v].keypoints)
      throw std::invalid_argument("grid encoder: view " + std::to_string(v) + " has no keypoint list");
    int32_t* chosen = chosen_out ? chosen_out + v * cells : scratch_chosen.data();
    filled += encode_into(*inputs[v].keypoints, inputs[v].width, inputs[v].height, grid, seeds[v],
                          out + v * cells * kEncodedLd, chosen, seen);
  }
  return filled;
}

uint64_t encode_batch(std::span<const synth::View* const> views, uint32_t grid, std::span<const uint64_t> seeds,
                      float* out, int32_t* chosen_out) {
  std::vector<GridInput> inputs(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    if (!views[v]) throw std::invalid_argument("grid encoder: view " + std::to_string(v) + " is null");
    inputs[v] = {&views[v]->keypoints, views[v]->intrinsics.width, views[v]->intrinsics.height};
  }
  return encode_batch(inputs, grid, seeds, out, chosen_out);
}

}  // namespace sppnet::net
