#pragma once
// FNV-1a, 64 bits: the fingerprint of settings compared across ranks and shards, and of a map's content. Not a
// checksum against damage (the framing's CRC-32 is), only a way to tell two different things apart.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sppnet::synth {

struct Fnv1a {
  uint64_t h = 0xcbf29ce484222325ull;
  void add(const void* p, std::size_t n) {
    for (const unsigned char* b = static_cast<const unsigned char*>(p); n > 0; --n) h = (h ^ *b++) * 0x100000001b3ull;
  }
  template <typename T>
  void value(const T& v) { add(&v, sizeof v); }
};

inline uint64_t fnv1a(std::string_view text) {
  Fnv1a f;
  f.add(text.data(), text.size());
  return f.h;
}

}  // namespace sppnet::synth
