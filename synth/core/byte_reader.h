#pragma once
// Bounds-checked little-endian reading of a whole binary file. Every read names what it wanted, and a short
// file, a NaN or an impossible count becomes a FormatError naming the file, the record and the byte offset.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sppnet::synth {

class ByteReader {
 public:
  explicit ByteReader(std::string path);  // FormatError when the file cannot be read

  // The record that following reads belong to, e.g. "image 3 of 5"; it appears in messages.
  void set_record(std::string record) { record_ = std::move(record); }

  uint8_t u8(const char* what);
  uint32_t u32(const char* what);
  int32_t i32(const char* what);
  uint64_t u64(const char* what);
  int64_t i64(const char* what);
  float f32(const char* what);           // any bits: weights are checked by their owner
  double f64(const char* what);
  double finite_f64(const char* what);   // NaN and infinities are errors
  std::vector<float> f32s(std::size_t count, const char* what);
  std::string cstring(const char* what);  // up to and without the terminating NUL
  void bytes(unsigned char* out, std::size_t count, const char* what);

  // The whole file as read, and a way to stop reading before a trailer (e.g. a checksum) that is not data.
  const std::vector<unsigned char>& data() const { return data_; }
  void exclude_trailer(std::size_t bytes);

  // A count is plausible only if `count` records of at least `min_bytes` each fit in what is left; this stops
  // garbage counts before they become huge allocations.
  void check_count(uint64_t count, std::size_t min_bytes, const char* what);
  void expect_end(const std::string& what);

  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& expected, const std::string& found) const;

 private:
  uint64_t little_endian(std::size_t bytes, const char* what);
  std::string path_;
  std::vector<unsigned char> data_;
  std::size_t pos_ = 0;
  std::string record_;
};

}  // namespace sppnet::synth
