#include "synth/core/atomic_write.h"

#include <cstdio>
#include <system_error>

#include <unistd.h>

#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace fs = std::filesystem;

fs::path temporary_sibling(const fs::path& target) { return target.string() + ".tmp-" + std::to_string(::getpid()); }

fs::path aside_sibling(const fs::path& target) { return target.string() + ".old-" + std::to_string(::getpid()); }

void write_file_atomically(const std::string& path, std::span<const unsigned char> data) {
  const std::string temp = temporary_sibling(path).string();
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

void write_file_atomically(const std::string& path, std::string_view text) {
  write_file_atomically(path, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

void replace_folder(const fs::path& temp, const fs::path& target) {
  std::error_code ec;
  if (!fs::exists(target, ec)) {
    fs::rename(temp, target);
    return;
  }
  const fs::path old = aside_sibling(target);
  fs::remove_all(old, ec);
  fs::rename(target, old);
  fs::rename(temp, target);
  fs::remove_all(old, ec);
}

}  // namespace sppnet::synth
