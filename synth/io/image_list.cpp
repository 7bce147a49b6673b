#include "synth/io/image_list.h"

#include <unordered_map>

#include "synth/core/format_error.h"
#include "synth/io/cambridge.h"
#include "synth/io/text_lines.h"

namespace sppnet::synth::io {

std::vector<ListedName> read_image_list(const std::string& path) {
  TextLines in(path);
  std::vector<ListedName> out;
  std::string_view line;
  while (in.next_content(line)) {
    Tokens tok(in, line);
    out.push_back(ListedName{std::string(tok.image_name("an image name")), in.line_number()});
  }
  return out;
}

std::size_t apply_test_list(Map& map, const std::vector<ListedName>& test, const std::string& list_path) {
  std::unordered_map<std::string, std::size_t> exact, stem;
  for (std::size_t i = 0; i < map.views.size(); ++i) {
    exact.emplace(map.views[i].name, i);
    stem.emplace(name_without_extension(map.views[i].name), i);
  }
  for (View& v : map.views) {
    v.train = true;
    v.test = false;
  }
  std::unordered_map<std::size_t, std::size_t> listed_on;  // view → line
  for (const ListedName& e : test) {
    auto found = exact.find(e.name);
    if (found == exact.end()) {
      found = stem.find(name_without_extension(e.name));
      if (found == stem.end()) {
        throw FormatError::at_line(list_path, e.line, "the name of an image in the model", quote_found(e.name));
      }
    }
    const std::size_t view = found->second;
    const auto [first, fresh] = listed_on.try_emplace(view, e.line);
    if (!fresh) {
      throw FormatError::at_line(list_path, e.line, "each image once",
                                 quote_found(e.name) + " again (first on line " + std::to_string(first->second) + ")");
    }
    View& v = map.views[view];
    v.train = false;
    v.test = true;
  }
  return listed_on.size();
}

}  // namespace sppnet::synth::io
