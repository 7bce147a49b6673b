#include "synth/io/dataset_names.h"

#include <atomic>
#include <filesystem>

namespace sppnet::synth::io {

namespace {

std::atomic<bool> allowed{false};

}  // namespace

void allow_names_outside_dataset(bool allow) { allowed = allow; }

std::string outside_dataset_reason(std::string_view name) {
  if (allowed) return "";
  const std::filesystem::path p{std::string(name)};
  if (p.is_absolute() || (!name.empty() && (name.front() == '/' || name.front() == '\\'))) return "an absolute path";
  for (const std::filesystem::path& part : p)
    if (part == "..") return "a '..' component";
  // Windows-style separators are plain characters on Linux; a "..\\" still reads as leaving the folder to a user.
  if (name.find("..\\") != std::string_view::npos || name.find("\\..") != std::string_view::npos)
    return "a '..' component";
  return "";
}

}  // namespace sppnet::synth::io
