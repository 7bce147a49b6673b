#pragma once
// The one way sppnet reads an image: the file's container is checked first (a PNG's chunks whole and matching
// their CRCs up to IEND; a JPEG starting with SOI and ending with EOI), so that a truncated or damaged image is a
// FormatError naming the file and what is wrong, before libpng or libjpeg print lines of their own; then OpenCV
// decodes it.
#include <string>

#include <opencv2/core.hpp>

namespace sppnet::synth {

// FormatError naming `path` when the file is missing, truncated or damaged, or does not decode.
void check_image_file(const std::string& path);

// check_image_file, then cv::imread(path, flags).
cv::Mat read_image(const std::string& path, int flags);

}  // namespace sppnet::synth
