#pragma once
// Procedural textures that never repeat, so SIFT finds distinctive keypoints everywhere: per surface, seeded
// multi-scale value noise in colour, then the material's structure (windows, bricks, tiles, planks, panels, …),
// each element varied, and random strokes, blobs and text glyphs on top. Deterministic given the seed.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/render/scene_description.h"

namespace sppnet::synth::render {

// Textures are at most this many texels a side; a larger surface gets coarser texels.
inline constexpr int kMaxTextureSide = 2048;

// A surface's texture: RGB, 8 bits per channel, as a pyramid for filtering (level i has 2^-i the texels).
// Texels are square: `texels_per_metre` along both of the surface's edges at level 0.
struct Texture {
  std::vector<cv::Mat> levels;  // CV_8UC3, R G B
  double texels_per_metre = 0;
};

// The texture of `surface` at about `texel_size` metres per texel, drawn from `seed` alone.
Texture make_texture(const Surface& surface, double texel_size, uint64_t seed);

// The level-0 image only (the pyramid's base), for tests and previews.
cv::Mat draw_texture(const Surface& surface, double texel_size, uint64_t seed, double* texels_per_metre = nullptr);

}  // namespace sppnet::synth::render
