#pragma once
// The one exception type for bad input files: it names the file, where in it (line or record), what was
// expected and what was found, e.g. `reconstruction.nvm:12: expected 3 numbers for the camera centre,
// found "1.0 abc"`. The CLI prints what() after "error: " and exits with status 2.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sppnet::synth {

class FormatError : public std::runtime_error {
 public:
  // `location` is "12" for a line, "image 3" for a binary record, or empty for the whole file.
  FormatError(std::string file, std::string location, std::string expected, std::string found);

  static FormatError at_line(std::string file, std::size_t line, std::string expected, std::string found);
  static FormatError at_record(std::string file, std::string record, std::string expected, std::string found);
  static FormatError whole_file(std::string file, std::string expected, std::string found);

  const std::string& file() const { return file_; }
  const std::string& location() const { return location_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }

 private:
  std::string file_, location_, expected_, found_;
};

// `text` shortened and with control bytes escaped, so binary garbage stays one readable line.
std::string quote_found(std::string_view text);

}  // namespace sppnet::synth
