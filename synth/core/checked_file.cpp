#include "synth/core/checked_file.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include <zlib.h>

#include "synth/core/format_error.h"

namespace sppnet::synth {

namespace {

constexpr std::size_t kHeaderBytes = 16, kChecksumBytes = 4, kSizeOffset = 8;

uint32_t read_le32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

}  // namespace

uint32_t crc32_of(const unsigned char* p, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths; feed large buffers in pieces.
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

ByteWriter begin_checked_file(const FileKind& kind) {
  ByteWriter out;
  for (int i = 0; i < 4; ++i) out.u8(static_cast<uint8_t>(kind.magic[i]));
  out.u32(kind.version);
  out.u64(0);  // size, patched by finish_checked_file
  return out;
}

void finish_checked_file(ByteWriter& out, const std::string& path) {
  out.patch_u64(kSizeOffset, out.size() + kChecksumBytes);
  out.u32(crc32_of(out.data().data(), out.size()));
  write_file_atomically(path, out.data());
}

ByteReader open_checked_file(const std::string& path, const FileKind& kind, uint32_t* version_read) {
  ByteReader in(path);
  const std::vector<unsigned char>& d = in.data();
  const std::string what = std::string(kind.name) + " (magic " + kind.magic + ")";
  if (d.size() < 4 || std::memcmp(d.data(), kind.magic, 4) != 0) {
    const std::string head(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(d.size(), 4)));
    throw FormatError::whole_file(path, what, "magic " + quote_found(head));
  }
  const uint32_t magic_again = in.u32("the magic");  // step over it
  (void)magic_again;
  const uint32_t version = in.u32("the format version");
  const uint32_t oldest = kind.oldest == 0 ? kind.version : kind.oldest;
  if (version < oldest || version > kind.version) {
    const std::string range = oldest == kind.version ? std::to_string(kind.version)
                                                     : std::to_string(oldest) + " to " + std::to_string(kind.version);
    throw FormatError::whole_file(path, std::string(kind.name) + " version " + range,
                                  "version " + std::to_string(version));
  }
  if (d.size() < kHeaderBytes + kChecksumBytes) {
    throw FormatError::whole_file(path, "at least " + std::to_string(kHeaderBytes + kChecksumBytes) + " bytes",
                                  std::to_string(d.size()) + " (truncated)");
  }
  const uint64_t size = in.u64("the file size");
  if (size != d.size()) {
    const bool shorter = d.size() < size;
    throw FormatError::whole_file(path, std::to_string(size) + " bytes (the size its header gives)",
                                  std::to_string(d.size()) + (shorter ? " (truncated)" : " (trailing bytes)"));
  }
  if (size < kHeaderBytes + kChecksumBytes) {
    throw FormatError::whole_file(path, "at least " + std::to_string(kHeaderBytes + kChecksumBytes) + " bytes",
                                  std::to_string(size));
  }
  const uint32_t stored = read_le32(d.data() + d.size() - kChecksumBytes);
  const uint32_t actual = crc32_of(d.data(), d.size() - kChecksumBytes);
  if (stored != actual) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "CRC-32 %08x (stored %08x): the file is corrupt", actual, stored);
    throw FormatError::whole_file(path, "a matching checksum", buf);
  }
  in.exclude_trailer(kChecksumBytes);
  if (version_read) *version_read = version;
  return in;
}

}  // namespace sppnet::synth
