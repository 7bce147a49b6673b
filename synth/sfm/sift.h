#pragma once
// SIFT keypoints and descriptors with OpenCV's cv::SIFT, converted to our conventions (conventions.h):
// position +0.5 (pixel corners) less OpenCV's 0.25 px upscaling bias, scale = size/2 (σ), orientation in radians, descriptors uint8 (rounded,
// clamped to 0..255). Keypoints come sorted by (y, x, scale, orientation), so a run is reproducible whatever
// order OpenCV's own threads find them in.
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/core/parallel_for.h"  // ProgressFn
#include "synth/core/scene.h"

namespace sppnet::synth {

struct SiftOptions {
  int max_features = 8192;  // strongest kept (0: all); COLMAP's default is 8192 too
  int threads = 0;          // images extracted at once; 0: one per hardware thread
};

// SIFT of one 8-bit grayscale image.
std::vector<Keypoint> extract_sift(const cv::Mat& gray, const SiftOptions& options);

// OpenCV's float descriptor values (≈ 0..255 after its ×512 scaling) → uint8, rounded and clamped.
std::array<uint8_t, 128> descriptor_to_uint8(const float* values);

// Reads `images_dir`/view.name for every view (grayscale) and extracts SIFT, several images at once.
// A missing or undecodable image, or one whose size differs from the view's intrinsics, is a FormatError
// naming the image file; the first such error is rethrown after the workers stop.
std::vector<std::vector<Keypoint>> extract_sift_for_views(const std::vector<View>& views,
                                                          const std::string& images_dir, const SiftOptions& options,
                                                          const ProgressFn& progress = {});

// The same with the image file of each view chosen by `image_path` (datasets whose lists and files differ in
// extension, e.g. Cambridge's .jpg names for .png frames).
using ImagePathFn = std::function<std::string(const View&)>;
std::vector<std::vector<Keypoint>> extract_sift_for_views(const std::vector<View>& views,
                                                          const ImagePathFn& image_path, const SiftOptions& options,
                                                          const ProgressFn& progress = {});

// Query images of one camera (`sppnet localize`): reads each file (grayscale) and extracts SIFT exactly as for a
// workspace's views, several images at once. Images are never rescaled, as the network's input is normalised by
// `camera`: one of another size is a FormatError naming the file and both sizes, as is a missing or undecodable
// file. Every size is read from the files' headers before any extraction, so a bad image late in a long list fails
// at once.
std::vector<std::vector<Keypoint>> extract_sift_for_images(const std::vector<std::string>& paths,
                                                           const Intrinsics& camera, const SiftOptions& options,
                                                           const ProgressFn& progress = {});

}  // namespace sppnet::synth
