#include "synth/core/byte_reader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "synth/core/atomic_write.h"
#include "synth/core/format_error.h"

namespace sppnet::synth {

ByteReader::ByteReader(std::string path) : path_(std::move(path)) {
  // A folder opens as a stream on Linux and fails only when read, with the C++ library's own words; a FIFO blocks.
  if (const std::string kind = non_regular_kind(path_); !kind.empty())
    throw FormatError::whole_file(path_, "a readable file", kind);
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw FormatError::whole_file(path_, "a readable file", "none (missing or unreadable)");
  data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw FormatError::whole_file(path_, "a readable file", "a read error");
}

void ByteReader::fail(const std::string& expected, const std::string& found) const {
  const std::string at = "byte " + std::to_string(pos_);
  throw FormatError::at_record(path_, record_.empty() ? at : record_ + " (" + at + ")", expected, found);
}

uint64_t ByteReader::little_endian(std::size_t bytes, const char* what) {
  if (remaining() < bytes) {
    fail(std::to_string(bytes) + " bytes for " + what, std::to_string(remaining()) + " before end of file");
  }
  // Assembled byte by byte so the result does not depend on the host's byte order.
  uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(data_[pos_ + i]) << (8 * i);
  pos_ += bytes;
  return v;
}

uint8_t ByteReader::u8(const char* what) { return static_cast<uint8_t>(little_endian(1, what)); }
uint32_t ByteReader::u32(const char* what) { return static_cast<uint32_t>(little_endian(4, what)); }
int32_t ByteReader::i32(const char* what) { return static_cast<int32_t>(u32(what)); }
uint64_t ByteReader::u64(const char* what) { return little_endian(8, what); }
int64_t ByteReader::i64(const char* what) { return static_cast<int64_t>(u64(what)); }

float ByteReader::f32(const char* what) { return std::bit_cast<float>(u32(what)); }
double ByteReader::f64(const char* what) { return std::bit_cast<double>(u64(what)); }

std::vector<float> ByteReader::f32s(std::size_t count, const char* what) {
  check_count(count, 4, what);
  std::vector<float> v(count);
  for (float& x : v) x = f32(what);
  return v;
}

double ByteReader::finite_f64(const char* what) {
  const double v = std::bit_cast<double>(little_endian(8, what));
  if (!std::isfinite(v)) {
    pos_ -= 8;  // point at the bad value, not past it
    fail(std::string("a finite number for ") + what, std::isnan(v) ? "NaN" : "an infinity");
  }
  return v;
}

std::string ByteReader::cstring(const char* what) {
  for (std::size_t i = pos_; i < data_.size(); ++i) {
    if (data_[i] == 0) {
      std::string s(data_.begin() + static_cast<std::ptrdiff_t>(pos_), data_.begin() + static_cast<std::ptrdiff_t>(i));
      pos_ = i + 1;
      return s;
    }
  }
  fail(std::string("a NUL-terminated string for ") + what, "end of file first");
}

void ByteReader::bytes(unsigned char* out, std::size_t count, const char* what) {
  if (remaining() < count) {
    fail(std::to_string(count) + " bytes for " + what, std::to_string(remaining()) + " before end of file");
  }
  std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(pos_), count, out);
  pos_ += count;
}

void ByteReader::exclude_trailer(std::size_t bytes) {
  data_.resize(data_.size() - std::min(bytes, data_.size() - pos_));
}

void ByteReader::check_count(uint64_t count, std::size_t min_bytes, const char* what) {
  if (min_bytes > 0 && count > remaining() / min_bytes) {
    fail(std::to_string(count) + " " + what + " (at least " + std::to_string(min_bytes) + " bytes each)",
         std::to_string(remaining()) + " bytes left");
  }
}

void ByteReader::expect_end(const std::string& what) {
  if (remaining() != 0) fail("end of file after " + what, std::to_string(remaining()) + " more bytes");
}

}  // namespace sppnet::synth
