// COLMAP camera models → Intrinsics. Parameter orders follow COLMAP's documented models:
//   SIMPLE_PINHOLE f cx cy | PINHOLE fx fy cx cy | SIMPLE_RADIAL f cx cy k | RADIAL f cx cy k1 k2 |
//   OPENCV fx fy cx cy k1 k2 p1 p2. COLMAP's radial terms act on normalised coordinates, as ours do.
#include <array>
#include <cmath>
#include <string_view>

#include "synth/core/format_error.h"
#include "synth/io/colmap_model.h"

namespace sppnet::synth::io {

namespace {

struct ModelInfo {
  int32_t id;
  std::string_view name;
  int params;
};

// Ids as COLMAP's binary format numbers them.
constexpr std::array<ModelInfo, 11> kModels{{
    {0, "SIMPLE_PINHOLE", 3},
    {1, "PINHOLE", 4},
    {2, "SIMPLE_RADIAL", 4},
    {3, "RADIAL", 5},
    {4, "OPENCV", 8},
    {5, "OPENCV_FISHEYE", 8},
    {6, "FULL_OPENCV", 12},
    {7, "FOV", 5},
    {8, "SIMPLE_RADIAL_FISHEYE", 4},
    {9, "RADIAL_FISHEYE", 5},
    {10, "THIN_PRISM_FISHEYE", 12},
}};

constexpr uint64_t kMaxImageSide = 1 << 16;

}  // namespace

std::string colmap_model_name(int32_t model_id) {
  for (const ModelInfo& m : kModels) {
    if (m.id == model_id) return std::string(m.name);
  }
  return {};
}

int colmap_param_count(const std::string& model) {
  for (const ModelInfo& m : kModels) {
    if (m.name == model) return m.params;
  }
  return -1;
}

Intrinsics colmap_intrinsics(const ColmapCamera& cam, const std::string& file) {
  auto fail = [&](const std::string& expected, const std::string& found) -> void {
    throw FormatError(file, cam.where, expected + " for camera " + std::to_string(cam.id), found);
  };
  const int expected_params = colmap_param_count(cam.model);
  if (expected_params < 0) fail("a COLMAP camera model", quote_found(cam.model));
  if (static_cast<int>(cam.params.size()) != expected_params) {
    fail(std::to_string(expected_params) + " parameters of " + cam.model, std::to_string(cam.params.size()));
  }
  if (cam.width == 0 || cam.height == 0 || cam.width > kMaxImageSide || cam.height > kMaxImageSide) {
    fail("an image size in [1, 65536]", std::to_string(cam.width) + "x" + std::to_string(cam.height));
  }
  const std::vector<double>& p = cam.params;
  Intrinsics K;
  K.width = static_cast<int>(cam.width);
  K.height = static_cast<int>(cam.height);
  if (cam.model == "SIMPLE_PINHOLE" || cam.model == "SIMPLE_RADIAL" || cam.model == "RADIAL") {
    K.fx = K.fy = p[0];
    K.cx = p[1];
    K.cy = p[2];
    if (cam.model != "SIMPLE_PINHOLE") K.k1 = p[3];
    if (cam.model == "RADIAL") K.k2 = p[4];
  } else if (cam.model == "PINHOLE" || cam.model == "OPENCV") {
    K.fx = p[0];
    K.fy = p[1];
    K.cx = p[2];
    K.cy = p[3];
    if (cam.model == "OPENCV") {
      K.k1 = p[4];
      K.k2 = p[5];
      if (p[6] != 0 || p[7] != 0) {
        fail("OPENCV with p1 = p2 = 0 (tangential distortion is not supported)",
             "p1 " + std::to_string(p[6]) + ", p2 " + std::to_string(p[7]));
      }
    }
  } else {
    fail("a supported camera model (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)", cam.model);
  }
  for (double v : p) {
    if (!std::isfinite(v)) fail("finite camera parameters", "a NaN or infinity");
  }
  if (!(K.fx > 0 && K.fy > 0)) fail("positive focal lengths", std::to_string(K.fx) + ", " + std::to_string(K.fy));
  return K;
}

}  // namespace sppnet::synth::io
