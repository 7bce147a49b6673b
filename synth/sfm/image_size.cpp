#include "synth/sfm/image_size.h"

#include <cstdint>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace sppnet::synth {

namespace {

using Size = std::optional<std::pair<int, int>>;

uint32_t be(const unsigned char* p, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
  return v;
}

// PNG: 8-byte signature, then the IHDR chunk whose data starts with big-endian width and height.
Size png_size(const std::vector<unsigned char>& h) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (h.size() < 24 || !std::equal(sig, sig + 8, h.begin()) || !std::equal(h.begin() + 12, h.begin() + 16, "IHDR")) {
    return std::nullopt;
  }
  return std::pair<int, int>(static_cast<int>(be(&h[16], 4)), static_cast<int>(be(&h[20], 4)));
}

// JPEG: walk the marker segments to the first start-of-frame (SOF0..SOF15 except DHT, JPG, DAC), whose data
// is precision, height, width.
Size jpeg_size(std::ifstream& in) {
  unsigned char b[9];
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(b), 2) || b[0] != 0xFF || b[1] != 0xD8) return std::nullopt;
  while (in.read(reinterpret_cast<char*>(b), 4)) {
    if (b[0] != 0xFF) return std::nullopt;
    const unsigned marker = b[1];
    const uint32_t length = be(b + 2, 2);
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (!in.read(reinterpret_cast<char*>(b), 5)) return std::nullopt;
      return std::pair<int, int>(static_cast<int>(be(b + 3, 2)), static_cast<int>(be(b + 1, 2)));
    }
    if (length < 2) return std::nullopt;
    in.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::pair<int, int>> read_image_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<unsigned char> head(24);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (const Size s = png_size(head)) return s;
  in.clear();
  if (const Size s = jpeg_size(in)) return s;
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) return std::nullopt;
  return std::pair<int, int>(image.cols, image.rows);
}

}  // namespace sppnet::synth
