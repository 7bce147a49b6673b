#include "apps/report/progress_bar.h"

#include <algorithm>
#include <string>

#include <unistd.h>

namespace sppnet::apps {

void draw_progress_bar(std::FILE* out, const char* what, uint64_t done, uint64_t total, const char* units,
                       bool end_line) {
  constexpr uint64_t kWidth = 30;
  const uint64_t filled = total ? std::min(kWidth, kWidth * done / total) : kWidth;
  std::fprintf(out, "\r%s [%s%s] %llu/%llu %s", what, std::string(filled, '#').c_str(),
               std::string(kWidth - filled, ' ').c_str(), (unsigned long long)done, (unsigned long long)total, units);
  if (end_line && done == total) std::fprintf(out, "\n");
  std::fflush(out);
}

synth::ProgressFn progress_bar(const char* what, const char* units) {
  const bool tty = ::isatty(::fileno(stderr));
  return [what, units, tty](std::size_t done, std::size_t total) {
    if (tty) {
      draw_progress_bar(stderr, what, done, total, units, true);
    } else if (done == total) {
      std::fprintf(stderr, "%s: %zu %s\n", what, total, units);
      std::fflush(stderr);
    }
  };
}

}  // namespace sppnet::apps
