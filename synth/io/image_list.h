#pragma once
// Lists of image names (`--test-list FILE`): one name per line, as the model spells it or without its
// extension; blank lines and `#` comments are skipped; anything after the name (e.g. a Cambridge pose) is
// ignored.
#include <string>
#include <vector>

#include "synth/core/scene.h"

namespace sppnet::synth::io {

struct ListedName {
  std::string name;
  std::size_t line = 0;
};

std::vector<ListedName> read_image_list(const std::string& path);

// Marks the listed views test and every other view train. A name that matches no view, or one listed twice,
// is a FormatError naming the list and line. Returns how many views became test views.
std::size_t apply_test_list(Map& map, const std::vector<ListedName>& test, const std::string& list_path);

}  // namespace sppnet::synth::io
