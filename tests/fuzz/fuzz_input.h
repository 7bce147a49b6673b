#pragma once
// libFuzzer helpers: the bytes of one input written to a file the parser reads, and the one rule every target
// checks: a parser may throw synth::FormatError and nothing else; any other exception aborts (a finding).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "synth/core/format_error.h"

namespace sppnet::fuzz {

// A folder of this process under the temp directory, created once.
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("sppnet_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_input(const std::string& name, const uint8_t* data, std::size_t size) {
  const std::string path = (work_dir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

template <typename F>
void expect_only_format_errors(F&& f) {
  try {
    f();
  } catch (const synth::FormatError&) {
    // bad input, reported as it should be
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parser threw something other than FormatError: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "parser threw a non-std exception\n");
    std::abort();
  }
}

}  // namespace sppnet::fuzz
