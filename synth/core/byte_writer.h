#pragma once
// Little-endian writing into memory, the mirror of ByteReader; the bytes reach disk in one atomic step
// (synth/core/atomic_write.h), so a reader never sees half a file.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sppnet::synth {

class ByteWriter {
 public:
  void u8(uint8_t v) { little_endian(v, 1); }
  void u32(uint32_t v) { little_endian(v, 4); }
  void i32(int32_t v) { little_endian(static_cast<uint32_t>(v), 4); }
  void u64(uint64_t v) { little_endian(v, 8); }
  void f32(float v);
  void f64(double v);
  void f32s(const std::vector<float>& v);
  void cstring(std::string_view s);  // FormatError-free: a NUL inside `s` is a caller bug (std::invalid_argument)
  void bytes(const unsigned char* p, std::size_t count) { data_.insert(data_.end(), p, p + count); }

  // Overwrites 8 bytes already written at `offset` (sizes known only at the end).
  void patch_u64(std::size_t offset, uint64_t v);

  std::size_t size() const { return data_.size(); }
  const std::vector<unsigned char>& data() const { return data_; }

 private:
  void little_endian(uint64_t v, std::size_t bytes);
  std::vector<unsigned char> data_;
};


}  // namespace sppnet::synth
