#pragma once
// The SPIR-V of every kernel, compiled from shaders/ at build time and embedded in the binary.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace sppnet::rt {

struct SpirvEntry {
  const char* name;
  const uint32_t* words;
  size_t word_count;
};

// All variants listed in shaders/shaders.cmake (generated table).
const std::vector<SpirvEntry>& shader_table();

// The variant called `name`; throws std::out_of_range naming it when there is none.
const SpirvEntry& shader(std::string_view name);

}  // namespace sppnet::rt
