#include "synth/core/atomic_write.h"

#include <cstdio>
#include <system_error>

#include <unistd.h>

#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace fs = std::filesystem;

namespace {

std::string kind_of(const fs::file_status& st) {
  switch (st.type()) {
    case fs::file_type::directory: return "a folder";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

}  // namespace

std::string non_regular_kind(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return "";
  return kind_of(st);
}

fs::path write_target(const fs::path& path) {
  fs::path p = path;
  std::error_code ec;
  // Bounded, as the kernel bounds it: a loop of links ends in a path that is still a link, refused below.
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) break;
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p;
}

void require_regular_or_new(const std::string& path) {
  std::error_code ec;
  const fs::path target = write_target(path);
  const fs::file_status st = fs::symlink_status(target, ec);
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return;
  const std::string what = fs::is_symlink(st) ? "a loop of symbolic links" : kind_of(st);
  throw FormatError::whole_file(path, "a regular file to write (or a new name)", what);
}

fs::path temporary_sibling(const fs::path& target) { return target.string() + ".tmp-" + std::to_string(::getpid()); }

fs::path aside_sibling(const fs::path& target) { return target.string() + ".old-" + std::to_string(::getpid()); }

void write_file_atomically(const std::string& path, std::span<const unsigned char> data) {
  require_regular_or_new(path);
  const std::string target = write_target(path).string();
  const std::string temp = temporary_sibling(target).string();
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
  fs::rename(temp, target, ec);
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
