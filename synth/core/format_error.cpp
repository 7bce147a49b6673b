#include "synth/core/format_error.h"

#include <cstdio>

namespace sppnet::synth {

namespace {

std::string compose(const std::string& file, const std::string& location, const std::string& expected,
                    const std::string& found) {
  std::string m = file;
  if (!location.empty()) {
    // Lines read as `file:12:` (compiler style, clickable); records as `file: image 3:`.
    const bool is_line = location.find_first_not_of("0123456789") == std::string::npos;
    m += is_line ? ":" + location : ": " + location;
  }
  m += ": expected " + expected + ", found " + found;
  return m;
}

}  // namespace

FormatError::FormatError(std::string file, std::string location, std::string expected, std::string found)
    : std::runtime_error(compose(file, location, expected, found)),
      file_(std::move(file)),
      location_(std::move(location)),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

FormatError FormatError::at_line(std::string file, std::size_t line, std::string expected, std::string found) {
  return FormatError(std::move(file), std::to_string(line), std::move(expected), std::move(found));
}

FormatError FormatError::at_record(std::string file, std::string record, std::string expected,
                                   std::string found) {
  return FormatError(std::move(file), std::move(record), std::move(expected), std::move(found));
}

FormatError FormatError::whole_file(std::string file, std::string expected, std::string found) {
  return FormatError(std::move(file), "", std::move(expected), std::move(found));
}

std::string quote_found(std::string_view text) {
  constexpr std::size_t kMax = 60;
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (ch < 0x20 || ch == 0x7f || ch == '"' || ch == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    } else {
      out += static_cast<char>(ch);
    }
  }
  if (text.size() > kMax) out += "...";
  return out + "\"";
}

}  // namespace sppnet::synth
