#include "synth/render/image_renderer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "synth/core/clock.h"
#include "synth/core/parallel_for.h"

namespace sppnet::synth::render {

namespace {

int thread_count(int asked) {
  if (asked > 0) return asked;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Bilinear lookup at (s, t) ∈ [0, 1]² of one pyramid level; t = 1 is row 0.
Eigen::Vector3f bilinear(const cv::Mat& m, float s, float t) {
  const float x = std::clamp(s * m.cols - 0.5f, 0.f, float(m.cols - 1));
  const float y = std::clamp((1 - t) * m.rows - 0.5f, 0.f, float(m.rows - 1));
  const int x0 = int(x), y0 = int(y);
  const int x1 = std::min(x0 + 1, m.cols - 1), y1 = std::min(y0 + 1, m.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const cv::Vec3b* r0 = m.ptr<cv::Vec3b>(y0);
  const cv::Vec3b* r1 = m.ptr<cv::Vec3b>(y1);
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = r0[x0][c] + fx * (r0[x1][c] - r0[x0][c]);
    const float bottom = r1[x0][c] + fx * (r1[x1][c] - r1[x0][c]);
    out[c] = (top + fy * (bottom - top)) * (1.f / 255.f);
  }
  return out;
}

// The texture at (s, t), from the pyramid level whose texels are about `footprint_m` metres.
Eigen::Vector3f sample(const Texture& tex, float s, float t, float footprint_m) {
  const float texels = footprint_m * float(tex.texels_per_metre);
  const int level = texels <= 1 ? 0 : std::min(int(tex.levels.size()) - 1, int(std::floor(std::log2(texels) + 0.5f)));
  return bilinear(tex.levels[std::size_t(level)], s, t);
}

}  // namespace

uint64_t surface_seed(uint64_t seed, std::size_t index) {
  // splitmix64 of (seed, index): nearby seeds and indices give unrelated streams.
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Intrinsics demo_intrinsics(int width, int height) {
  if (width < 8 || height < 8 || width > 8192 || height > 8192) {
    throw std::invalid_argument("image size " + std::to_string(width) + "×" + std::to_string(height) +
                                " is out of range (8 to 8192 pixels a side)");
  }
  const double f = 525.0 * width / 640.0;
  return {.width = width, .height = height, .fx = f, .fy = f, .cx = width / 2.0, .cy = height / 2.0};
}

ImageRenderer::ImageRenderer(const SceneDescription& scene, uint64_t seed, int threads)
    : scene_(scene), threads_(thread_count(threads)), caster_(scene.surfaces, threads) {
  const Clock::time_point start = Clock::now();
  for (const Surface& f : scene_.surfaces) {
    frames_.push_back({f.corner.cast<float>(), (f.u / f.u.squaredNorm()).cast<float>(),
                       (f.v / f.v.squaredNorm()).cast<float>(), f.normal().cast<float>()});
  }
  textures_.resize(scene_.surfaces.size());
  parallel_for(textures_.size(), threads_, [&](std::size_t i) {
    textures_[i] = make_texture(scene_.surfaces[i], scene_.texel_size, surface_seed(seed, i));
  });
  texture_seconds_ = seconds_since(start);
}

std::size_t ImageRenderer::texel_count() const {
  std::size_t n = 0;
  for (const Texture& t : textures_) n += t.levels[0].total();
  return n;
}

void ImageRenderer::shade_pixels(const Eigen::Vector3f& origin, const Eigen::Vector3f dirs[8], bool second,
                                 float pixel_angle, Eigen::Vector3f out[2], int& sky) const {
  constexpr int kRays = 8;
  bool valid[kRays];
  for (int i = 0; i < kRays; ++i) valid[i] = i < 4 || second;
  const Eigen::Vector3f origins[kRays] = {origin, origin, origin, origin, origin, origin, origin, origin};
  std::optional<RayHit> hits[kRays];
  caster_.intersect8(origins, dirs, valid, hits);

  const Light& L = scene_.light;
  Eigen::Vector3f colour[kRays], points[kRays], to_light[kRays];
  float diffuse[kRays] = {}, far[kRays] = {};
  bool shadow_ray[kRays] = {};
  bool any_shadow_ray = false;
  for (int i = 0; i < kRays; ++i) {
    if (!valid[i]) continue;
    const Eigen::Vector3f& dir = dirs[i];
    if (!hits[i]) {
      ++sky;
      const float up = std::clamp(dir.z(), 0.f, 1.f);
      colour[i] = scene_.sky.horizon + (scene_.sky.zenith - scene_.sky.horizon) * std::sqrt(up);
      continue;
    }
    const Frame& f = frames_[std::size_t(hits[i]->surface)];
    const float d = hits[i]->distance;
    const Eigen::Vector3f p = origin + d * dir;
    const Eigen::Vector3f local = p - f.corner;
    Eigen::Vector3f n = f.normal;
    if (n.dot(dir) > 0) n = -n;  // two-sided: the side the ray sees
    const float cos_view = std::max(0.05f, -n.dot(dir));
    // The ray's footprint on the surface: between its short (d·θ) and long (d·θ/cos) axes.
    const float footprint = d * pixel_angle / std::sqrt(cos_view);
    colour[i] = sample(textures_[std::size_t(hits[i]->surface)], local.dot(f.u_dual), local.dot(f.v_dual), footprint);
    float light_distance = std::numeric_limits<float>::infinity();
    if (L.is_sun) {
      to_light[i] = L.direction.cast<float>();
    } else {
      to_light[i] = L.position.cast<float>() - p;
      light_distance = to_light[i].norm();
      to_light[i] /= std::max(light_distance, 1e-6f);
    }
    diffuse[i] = std::max(0.f, n.dot(to_light[i]));
    const float eps = 1e-3f * std::max(1.f, d);
    points[i] = p + eps * n;
    far[i] = light_distance - eps;
    shadow_ray[i] = diffuse[i] > 0 && L.shadows;
    any_shadow_ray |= shadow_ray[i];
  }
  if (any_shadow_ray) {
    bool blocked[kRays];
    caster_.occluded8(points, to_light, far, shadow_ray, blocked);
    for (int i = 0; i < kRays; ++i) {
      if (blocked[i]) diffuse[i] = 0;
    }
  }
  const float ambient = float(L.ambient);
  for (int i = 0; i < kRays; ++i) {
    if (valid[i] && hits[i]) colour[i] *= ambient + (1 - ambient) * diffuse[i];
  }
  for (int k = 0; k < 2; ++k) {
    out[k] = 0.25f * (colour[4 * k] + colour[4 * k + 1] + colour[4 * k + 2] + colour[4 * k + 3]);
  }
}

RenderedImage ImageRenderer::render(const Intrinsics& K, const Pose& pose) const {
  if (K.width <= 0 || K.height <= 0 || K.fx <= 0 || K.fy <= 0) throw std::invalid_argument("render: bad intrinsics");
  if (K.k1 != 0 || K.k2 != 0) throw std::invalid_argument("render: only undistorted pinhole cameras are drawn");
  const Eigen::Matrix3f Rt = pose.rotation().transpose().cast<float>();  // camera → world
  const Eigen::Vector3f origin = pose.c.cast<float>();
  constexpr int kSub = 2;
  const float pixel_angle = float(1.0 / (kSub * std::min(K.fx, K.fy)));

  RenderedImage out;
  out.bgr.create(K.height, K.width, CV_8UC3);
  std::vector<int> sky_rays(std::size_t(K.height), 0);
  parallel_for(std::size_t(K.height), threads_, [&](std::size_t r) {
    const int y = int(r);
    cv::Vec3b* row = out.bgr.ptr<cv::Vec3b>(y);
    int sky_count = 0;
    for (int x = 0; x < K.width; x += 2) {
      const bool second = x + 1 < K.width;
      Eigen::Vector3f dirs[2 * kSub * kSub];
      for (int k = 0; k < 2; ++k) {
        for (int sy = 0; sy < kSub; ++sy) {
          for (int sx = 0; sx < kSub; ++sx) {
            // Pixel (0, 0) is the top-left corner of the top-left pixel: samples at x + 1/4 and x + 3/4.
            const double px = x + k + (sx + 0.5) / kSub, py = y + (sy + 0.5) / kSub;
            const Eigen::Vector3f d_cam(float((px - K.cx) / K.fx), float((py - K.cy) / K.fy), 1.f);
            dirs[k * kSub * kSub + sy * kSub + sx] = (Rt * d_cam).normalized();
          }
        }
      }
      Eigen::Vector3f colour[2];
      shade_pixels(origin, dirs, second, pixel_angle, colour, sky_count);
      for (int k = 0; k < (second ? 2 : 1); ++k) {
        const Eigen::Vector3f c = 255.f * colour[k];
        row[x + k] = cv::Vec3b(cv::saturate_cast<uchar>(c.z()), cv::saturate_cast<uchar>(c.y()),
                               cv::saturate_cast<uchar>(c.x()));
      }
    }
    sky_rays[std::size_t(y)] = sky_count;
  });
  long total = 0;
  for (int c : sky_rays) total += c;
  out.sky_fraction = double(total) / (double(K.width) * K.height * kSub * kSub);
  return out;
}

}  // namespace sppnet::synth::render
