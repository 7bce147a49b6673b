#pragma once
// The framing every binary file sppnet writes shares (view stores, the map, synthetic stores, checkpoints):
//
//   offset 0   4 bytes   magic, e.g. "SPPV"
//          4   uint32    format version
//          8   uint64    size of the whole file in bytes, checksum included (tells truncation from corruption)
//         16   …         payload
//   size − 4   uint32    CRC-32 (zlib's crc32) of every byte before it
//
// All integers little-endian, floating point as IEEE-754 binary64, so files move between machines unchanged.
#include <cstdint>
#include <string>

#include "synth/core/atomic_write.h"
#include "synth/core/byte_reader.h"
#include "synth/core/byte_writer.h"

namespace sppnet::synth {

struct FileKind {
  const char* magic;        // 4 characters
  uint32_t version;         // written, and the newest read
  const char* name;         // for messages: "a view store"
  uint32_t oldest = 0;      // the oldest version still read; 0: `version` only
};

// A writer with the header in place; the payload follows.
ByteWriter begin_checked_file(const FileKind& kind);
// Fills in the size, appends the checksum and writes the file atomically.
void finish_checked_file(ByteWriter& out, const std::string& path);

// Reads `path` and checks magic, version, size and checksum, in that order, each failure a FormatError naming
// the file. The returned reader stands at the payload and ends before the checksum; `version`, when given, gets
// the file's version (one of kind.oldest…kind.version).
ByteReader open_checked_file(const std::string& path, const FileKind& kind, uint32_t* version = nullptr);

// CRC-32 (zlib's) of `n` bytes.
uint32_t crc32_of(const unsigned char* p, std::size_t n);

}  // namespace sppnet::synth
