#pragma once
// Text the verbs write as reports (CSV files): numbers that read back exactly, quoted fields, atomic files.
#include <string>

namespace sppnet::apps {

// The shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string exact(double v);

// RFC 4180: a field with a comma, quote or line break goes in quotes, its quotes doubled.
std::string csv_field(const std::string& s);

// Writes `text` to `path` in one step (a temporary file renamed over it), creating its folder if needed.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace sppnet::apps
