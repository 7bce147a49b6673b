#pragma once
// Images of a scene description through a pinhole camera: 2×2 rays per pixel, the nearest surface's texture
// sampled bilinearly at the pyramid level of the ray's footprint, Lambert shading from the sun or the lamp plus
// ambient light, hard shadows, and a sky gradient where nothing is hit. Rows are shared among threads.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/render/procedural_texture.h"
#include "synth/render/raycaster.h"
#include "synth/render/scene_description.h"
#include "synth/core/scene.h"

namespace sppnet::synth::render {

struct RenderedImage {
  cv::Mat bgr;                // CV_8UC3, as cv::imwrite takes it
  double sky_fraction = 0;    // share of the rays that hit nothing
};

class ImageRenderer {
 public:
  // Draws every surface's texture (seeded by `seed` and the surface's index) and builds the BVH; `threads`
  // (0: all cores) draw textures and, later, the rows of each image.
  ImageRenderer(const SceneDescription& scene, uint64_t seed, int threads = 0);

  // The image `pose` sees with `camera` (pinhole; distortion coefficients must be zero).
  RenderedImage render(const Intrinsics& camera, const Pose& pose) const;

  const RayCaster& ray_caster() const { return caster_; }
  const SceneDescription& scene() const { return scene_; }
  double texture_seconds() const { return texture_seconds_; }
  std::size_t texel_count() const;  // level-0 texels of all textures

 private:
  // Two neighbouring pixels' 2×2 rays (rays 0–3 and 4–7), shaded and averaged into RGB 0..1; `second` false
  // leaves the second pixel out (the end of an odd row). `sky` counts the rays that hit nothing.
  void shade_pixels(const Eigen::Vector3f& origin, const Eigen::Vector3f dirs[8], bool second, float pixel_angle,
                    Eigen::Vector3f out[2], int& sky) const;

  // A surface in the form the shading needs per ray: s = (p − corner)·u_dual, t = (p − corner)·v_dual.
  struct Frame {
    Eigen::Vector3f corner, u_dual, v_dual, normal;
  };

  SceneDescription scene_;
  std::vector<Frame> frames_;
  int threads_;
  std::vector<Texture> textures_;  // one per surface
  RayCaster caster_;
  double texture_seconds_ = 0;
};

// The seed of surface `index`'s texture: independent streams for every surface.
uint64_t surface_seed(uint64_t seed, std::size_t index);

// Pinhole intrinsics of the demo renders: fx = fy = 525 at 640 px wide (scaled with the width), principal point
// at the image centre (in pixel-corner coordinates), no distortion.
Intrinsics demo_intrinsics(int width, int height);

}  // namespace sppnet::synth::render
