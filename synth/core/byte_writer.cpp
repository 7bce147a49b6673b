#include "synth/core/byte_writer.h"

#include <bit>
#include <stdexcept>

namespace sppnet::synth {

void ByteWriter::little_endian(uint64_t v, std::size_t bytes) {
  // Byte by byte so the file does not depend on the host's byte order.
  for (std::size_t i = 0; i < bytes; ++i) data_.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

void ByteWriter::f32(float v) { little_endian(std::bit_cast<uint32_t>(v), 4); }
void ByteWriter::f64(double v) { little_endian(std::bit_cast<uint64_t>(v), 8); }

void ByteWriter::f32s(const std::vector<float>& v) {
  data_.reserve(data_.size() + 4 * v.size());
  for (float x : v) f32(x);
}

void ByteWriter::cstring(std::string_view s) {
  if (s.find('\0') != std::string_view::npos) throw std::invalid_argument("a name contains a NUL byte");
  data_.insert(data_.end(), s.begin(), s.end());
  data_.push_back(0);
}

void ByteWriter::patch_u64(std::size_t offset, uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) data_.at(offset + i) = static_cast<unsigned char>(v >> (8 * i));
}


}  // namespace sppnet::synth
