#pragma once
// Image sizes without decoding whole images: NVM stores none, and the principal point is the image centre.
#include <optional>
#include <string>
#include <utility>

namespace sppnet::synth {

// (width, height) from a PNG's IHDR or a JPEG's SOF header, decoding with OpenCV for other formats; nothing
// when the file is missing or not an image.
std::optional<std::pair<int, int>> read_image_size(const std::string& path);

}  // namespace sppnet::synth
