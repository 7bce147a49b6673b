#pragma once
// The framing every binary file of a workspace shares (view stores, the map):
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

#include "synth/io/byte_reader.h"
#include "synth/io/byte_writer.h"

namespace sppnet::synth::io {

struct FileKind {
  const char* magic;  // 4 characters
  uint32_t version;
  const char* name;   // for messages: "a view store"
};

// A writer with the header in place; the payload follows.
ByteWriter begin_checked_file(const FileKind& kind);
// Fills in the size, appends the checksum and writes the file atomically.
void finish_checked_file(ByteWriter& out, const std::string& path);

// Reads `path` and checks magic, version, size and checksum, in that order, each failure a FormatError naming
// the file. The returned reader stands at the payload and ends before the checksum.
ByteReader open_checked_file(const std::string& path, const FileKind& kind);

}  // namespace sppnet::synth::io
