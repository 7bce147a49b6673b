#include "runtime/shaders.h"

#include <stdexcept>
#include <string>

namespace sppnet::rt {

const SpirvEntry& shader(std::string_view name) {
  for (const SpirvEntry& e : shader_table())
    if (name == e.name) return e;
  throw std::out_of_range("no embedded shader named '" + std::string(name) + "'");
}

}  // namespace sppnet::rt
