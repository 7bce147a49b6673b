#pragma once
// Line-oriented reading of text formats with strict number parsing: every token is checked, NaN and
// infinities are rejected, and every failure is a FormatError naming the file and line.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "synth/core/format_error.h"

namespace sppnet::synth::io {

// The whole file in memory, handed out line by line (CR of CRLF endings removed).
class TextLines {
 public:
  // Throws FormatError when the file cannot be read.
  explicit TextLines(std::string path);

  // The next line, blank or not; false at end of file.
  bool next(std::string_view& line);
  // The next line that is neither blank nor a `#` comment; false at end of file.
  bool next_content(std::string_view& line);
  // Like next_content, but end of file is an error: "expected <what>, found end of file".
  std::string_view require_content(const std::string& what);

  std::size_t line_number() const { return line_no_; }  // 1-based number of the line last returned
  const std::string& path() const { return path_; }  // as the caller gave it; errors name it

  [[noreturn]] void fail(const std::string& expected, const std::string& found) const;

 private:
  std::string path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

// Whitespace-separated tokens of one line, consumed front to back.
class Tokens {
 public:
  Tokens(const TextLines& src, std::string_view line);

  bool empty() const { return next_ == tokens_.size(); }
  std::size_t remaining() const { return tokens_.size() - next_; }

  std::string_view word(const std::string& what);
  // A word that names an image of the dataset: refused when it leaves the dataset's folder (dataset_names.h).
  std::string_view image_name(const std::string& what);
  double number(const std::string& what);  // finite double
  int64_t integer(const std::string& what, int64_t min, int64_t max);
  template <std::size_t N>
  std::array<double, N> numbers(const std::string& what);
  // Error unless the line is used up: trailing tokens usually mean a wrong count earlier on.
  void expect_end(const std::string& what);

  [[noreturn]] void fail(const std::string& expected, const std::string& found) const { src_.fail(expected, found); }

 private:
  std::string found_from(std::size_t first, std::size_t count) const;
  const TextLines& src_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 0;
};

// Strict parses of a whole token; false on anything else (partial numbers, NaN, inf, overflow).
bool parse_finite_double(std::string_view token, double& out);
bool parse_int64(std::string_view token, int64_t& out);
std::vector<std::string_view> split_whitespace(std::string_view line);

template <std::size_t N>
std::array<double, N> Tokens::numbers(const std::string& what) {
  std::array<double, N> out{};
  const std::size_t first = next_;
  for (std::size_t i = 0; i < N; ++i) {
    if (empty() || !parse_finite_double(tokens_[next_], out[i])) {
      const std::size_t count = std::min(N, tokens_.size() - first);
      fail(std::to_string(N) + " numbers for " + what, found_from(first, count));
    }
    ++next_;
  }
  return out;
}

}  // namespace sppnet::synth::io
