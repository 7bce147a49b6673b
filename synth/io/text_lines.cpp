#include "synth/io/text_lines.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "synth/core/atomic_write.h"
#include "synth/io/dataset_names.h"

namespace sppnet::synth::io {

TextLines::TextLines(std::string path) : path_(std::move(path)) {
  if (const std::string kind = non_regular_kind(path_); !kind.empty())
    throw FormatError::whole_file(path_, "a readable file", kind);  // a folder fails late, a FIFO blocks
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw FormatError::whole_file(path_, "a readable file", "none (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw FormatError::whole_file(path_, "a readable file", "a read error");
  text_ = std::move(ss).str();
}

bool TextLines::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  std::size_t end = text_.find('\n', pos_);
  if (end == std::string::npos) end = text_.size();
  line = std::string_view(text_).substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end + 1;
  ++line_no_;
  return true;
}

bool TextLines::next_content(std::string_view& line) {
  while (next(line)) {
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos) continue;
    if (line[first] == '#') continue;
    return true;
  }
  return false;
}

std::string_view TextLines::require_content(const std::string& what) {
  std::string_view line;
  if (!next_content(line)) {
    // Point at the line after the last one: that is where the missing content should have been.
    throw FormatError::at_line(path_, line_no_ + 1, what, "end of file");
  }
  return line;
}

void TextLines::fail(const std::string& expected, const std::string& found) const {
  throw FormatError::at_line(path_, line_no_, expected, found);
}

Tokens::Tokens(const TextLines& src, std::string_view line) : src_(src), tokens_(split_whitespace(line)) {}

std::string Tokens::found_from(std::size_t first, std::size_t count) const {
  if (count == 0) return "end of line";
  const char* begin = tokens_[first].data();
  const char* end = tokens_[first + count - 1].data() + tokens_[first + count - 1].size();
  return quote_found(std::string_view(begin, static_cast<std::size_t>(end - begin)));
}

std::string_view Tokens::word(const std::string& what) {
  if (empty()) fail(what, "end of line");
  return tokens_[next_++];
}

std::string_view Tokens::image_name(const std::string& what) {
  const std::string_view name = word(what);
  if (const std::string reason = outside_dataset_reason(name); !reason.empty()) {
    fail(kNameInsideDataset, quote_found(name) + ", " + reason);
  }
  return name;
}

double Tokens::number(const std::string& what) {
  if (empty()) fail("a number for " + what, "end of line");
  double v = 0;
  if (!parse_finite_double(tokens_[next_], v)) fail("a number for " + what, found_from(next_, 1));
  ++next_;
  return v;
}

int64_t Tokens::integer(const std::string& what, int64_t min, int64_t max) {
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "] for " + what;
  if (empty()) fail(expected, "end of line");
  int64_t v = 0;
  if (!parse_int64(tokens_[next_], v) || v < min || v > max) fail(expected, found_from(next_, 1));
  ++next_;
  return v;
}

void Tokens::expect_end(const std::string& what) {
  if (!empty()) fail("end of line after " + what, found_from(next_, remaining()));
}

namespace {
// The whole token as one number. from_chars rejects a leading '+', which C's printf never writes but hand-edited
// files may hold, so it is accepted here (once, and not before a sign).
template <class T>
bool parse_whole(std::string_view token, T& out) {
  if (token.empty()) return false;
  if (token.front() == '+') {
    token.remove_prefix(1);
    if (token.empty() || token.front() == '-' || token.front() == '+') return false;
  }
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}
}  // namespace

bool parse_finite_double(std::string_view token, double& out) { return parse_whole(token, out) && std::isfinite(out); }

bool parse_int64(std::string_view token, int64_t& out) { return parse_whole(token, out); }

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace sppnet::synth::io
