#include "synth/io/byte_writer.h"

#include <bit>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

#include "synth/format_error.h"

namespace sppnet::synth::io {

void ByteWriter::little_endian(uint64_t v, std::size_t bytes) {
  // Byte by byte so the file does not depend on the host's byte order.
  for (std::size_t i = 0; i < bytes; ++i) data_.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

void ByteWriter::f64(double v) { little_endian(std::bit_cast<uint64_t>(v), 8); }

void ByteWriter::cstring(std::string_view s) {
  if (s.find('\0') != std::string_view::npos) throw std::invalid_argument("a name contains a NUL byte");
  data_.insert(data_.end(), s.begin(), s.end());
  data_.push_back(0);
}

void ByteWriter::patch_u64(std::size_t offset, uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) data_.at(offset + i) = static_cast<unsigned char>(v >> (8 * i));
}

void write_file_atomically(const std::string& path, const std::vector<unsigned char>& data) {
  namespace fs = std::filesystem;
  // Same folder as the target, so the rename never crosses file systems; the pid keeps writers apart.
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) throw FormatError::whole_file(path, "a writable location", "cannot create " + fs::path(temp).filename().string());
  const bool written = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!(written && flushed && closed)) {
    fs::remove(temp, ec);
    throw FormatError::whole_file(path, "room to write " + std::to_string(data.size()) + " bytes", "a write error");
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw FormatError::whole_file(path, "a file that can be replaced", ec.message());
  }
}

}  // namespace sppnet::synth::io
