#include "apps/report/text_report.h"

#include <charconv>
#include <filesystem>
#include <vector>

#include "synth/core/atomic_write.h"
#include "synth/core/format_error.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

std::string exact(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw synth::FormatError::whole_file(path, "a folder that can be created", ec.message());
  }
  synth::write_file_atomically(path, std::span<const unsigned char>(bytes));
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_bytes_atomically(path, std::vector<unsigned char>(text.begin(), text.end()));
}

}  // namespace sppnet::apps
