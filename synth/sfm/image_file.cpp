#include "synth/sfm/image_file.h"

#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "synth/core/checked_file.h"  // crc32_of
#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace {

uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// Every chunk whole and matching its CRC, up to IEND (PNG specification, section 5).
void check_png(const std::string& path, const std::vector<unsigned char>& d) {
  std::size_t at = 8;
  while (true) {
    if (d.size() - at < 12) {
      throw FormatError::whole_file(path, "a complete PNG (chunks up to IEND)",
                                    "the file truncated at byte " + std::to_string(d.size()));
    }
    const uint32_t length = be32(&d[at]);
    const std::string type(d.begin() + std::ptrdiff_t(at + 4), d.begin() + std::ptrdiff_t(at + 8));
    if (length > d.size() - at - 12) {
      throw FormatError::whole_file(path, "a complete PNG (chunks up to IEND)",
                                    "chunk " + quote_found(type) + " at byte " + std::to_string(at) +
                                        " cut off by the end of the file (" + std::to_string(d.size()) + " bytes)");
    }
    const uint32_t stored = be32(&d[at + 8 + length]);
    if (crc32_of(&d[at + 4], 4 + std::size_t(length)) != stored) {
      throw FormatError::whole_file(path, "a PNG whose chunks match their CRCs",
                                    "chunk " + quote_found(type) + " at byte " + std::to_string(at) + " damaged");
    }
    if (type == "IEND") return;
    at += 12 + length;
  }
}

// SOI first and EOI at the end (a few trailing bytes, as some cameras write, are allowed).
void check_jpeg(const std::string& path, const std::vector<unsigned char>& d) {
  constexpr std::size_t kTrailer = 4096;
  for (std::size_t i = d.size() - 1; i >= 3 && d.size() - i <= kTrailer; --i) {
    if (d[i - 1] == 0xFF && d[i] == 0xD9) return;
  }
  throw FormatError::whole_file(path, "a complete JPEG (ending with its EOI marker)", "the file cut off");
}

}  // namespace

void check_image_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError::whole_file(path, "a readable image", "a missing or unreadable file");
  const std::vector<unsigned char> d{std::istreambuf_iterator<char>(in), {}};
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (d.size() >= 8 && std::equal(png, png + 8, d.begin())) return check_png(path, d);
  if (d.size() >= 4 && d[0] == 0xFF && d[1] == 0xD8) return check_jpeg(path, d);
  // Other formats (TIFF, BMP, …) go to OpenCV as they are.
}

cv::Mat read_image(const std::string& path, int flags) {
  check_image_file(path);
  cv::Mat image = cv::imread(path, flags);
  if (image.empty()) throw FormatError::whole_file(path, "a readable image", "a missing or undecodable file");
  return image;
}

}  // namespace sppnet::synth
