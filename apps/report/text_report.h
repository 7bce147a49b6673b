#pragma once
// Text the verbs write as reports (CSV files, images): numbers that read back exactly, quoted fields, atomic files.
#include <string>
#include <vector>

namespace sppnet::apps {

// The shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string exact(double v);

// RFC 4180: a field with a comma, quote or line break goes in quotes, its quotes doubled.
std::string csv_field(const std::string& s);

// Writes `text` to `path` in one step (a temporary file renamed over it), creating its folder if needed.
void write_text_atomically(const std::string& path, const std::string& text);

// The same for any file's bytes (an encoded image).
void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes);

}  // namespace sppnet::apps
