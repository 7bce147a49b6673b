#include "synth/sfm/sift.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <tuple>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "synth/core/conventions.h"
#include "synth/core/parallel_for.h"
#include "synth/sfm/image_file.h"
#include "synth/sfm/image_size.h"
#include "synth/core/format_error.h"

namespace sppnet::synth {

std::array<uint8_t, 128> descriptor_to_uint8(const float* values) {
  std::array<uint8_t, 128> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float v = std::isfinite(values[i]) ? values[i] : 0.f;
    out[i] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  return out;
}

std::vector<Keypoint> extract_sift(const cv::Mat& gray, const SiftOptions& options) {
  // Lowe's parameters (OpenCV's defaults); float descriptors so the uint8 rounding is ours and documented.
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(std::max(0, options.max_features), 3, 0.04, 10, 1.6, CV_32F);
  std::vector<cv::KeyPoint> found;
  cv::Mat descriptors;
  sift->detectAndCompute(gray, cv::noArray(), found, descriptors);

  std::vector<Keypoint> out(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const cv::KeyPoint& f = found[i];
    const Eigen::Vector2d px = opencv_sift_pixel_to_pixel(f.pt.x, f.pt.y);
    out[i].x = px.x();
    out[i].y = px.y();
    out[i].scale = opencv_size_to_scale(f.size);
    out[i].orientation = opencv_angle_to_orientation(f.angle);
    out[i].descriptor = descriptor_to_uint8(descriptors.ptr<float>(static_cast<int>(i)));
  }
  auto order = [](const Keypoint& a, const Keypoint& b) {
    return std::tie(a.y, a.x, a.scale, a.orientation, a.descriptor) <
           std::tie(b.y, b.x, b.scale, b.orientation, b.descriptor);
  };
  std::sort(out.begin(), out.end(), order);
  return out;
}

std::vector<std::vector<Keypoint>> extract_sift_for_views(const std::vector<View>& views,
                                                          const std::string& images_dir, const SiftOptions& options,
                                                          const ProgressFn& progress) {
  const ImagePathFn in_folder = [&](const View& v) { return (std::filesystem::path(images_dir) / v.name).string(); };
  return extract_sift_for_views(views, in_folder, options, progress);
}

namespace {

// An image file to extract and the size it must have.
struct ImageJob {
  std::string path;
  int width = 0, height = 0;
};

FormatError unreadable(const std::string& path) {
  return FormatError::whole_file(path, "a readable image", "a missing or undecodable file");
}

FormatError wrong_size(const ImageJob& job, int width, int height, const std::string& size_note) {
  return FormatError::whole_file(
      job.path, std::to_string(job.width) + "x" + std::to_string(job.height) + " pixels (" + size_note + ")",
      std::to_string(width) + "x" + std::to_string(height));
}

// Several images at once (synth/core/parallel_for.h), the first error rethrown once the workers stop.
std::vector<std::vector<Keypoint>> extract_jobs(const std::vector<ImageJob>& jobs, const std::string& size_note,
                                                const SiftOptions& options, const ProgressFn& progress) {
  std::vector<std::vector<Keypoint>> out(jobs.size());
  parallel_for(
      jobs.size(), options.threads,
      [&](std::size_t i) {
        const ImageJob& job = jobs[i];
        const cv::Mat gray = read_image(job.path, cv::IMREAD_GRAYSCALE);
        if (gray.cols != job.width || gray.rows != job.height) throw wrong_size(job, gray.cols, gray.rows, size_note);
        out[i] = extract_sift(gray, options);
      },
      progress);
  return out;
}

}  // namespace

std::vector<std::vector<Keypoint>> extract_sift_for_views(const std::vector<View>& views,
                                                          const ImagePathFn& image_path, const SiftOptions& options,
                                                          const ProgressFn& progress) {
  std::vector<ImageJob> jobs;
  jobs.reserve(views.size());
  for (const View& v : views) jobs.push_back({image_path(v), v.intrinsics.width, v.intrinsics.height});
  return extract_jobs(jobs, "the model's size", options, progress);
}

std::vector<std::vector<Keypoint>> extract_sift_for_images(const std::vector<std::string>& paths,
                                                           const Intrinsics& camera, const SiftOptions& options,
                                                           const ProgressFn& progress) {
  const std::string note = "the camera's size; images are not rescaled";
  std::vector<ImageJob> jobs;
  jobs.reserve(paths.size());
  for (const std::string& path : paths) {
    const ImageJob job{path, camera.width, camera.height};
    const auto size = read_image_size(path);
    if (!size) throw unreadable(path);
    if (*size != std::make_pair(camera.width, camera.height)) throw wrong_size(job, size->first, size->second, note);
    jobs.push_back(job);
  }
  return extract_jobs(jobs, note, options, progress);
}

}  // namespace sppnet::synth
