#include "apps/workspace/stale_files.h"

#include <cerrno>
#include <filesystem>
#include <string_view>

#include <signal.h>
#include <unistd.h>

namespace sppnet::apps {

namespace fs = std::filesystem;

bool process_exists(long pid) {
  if (pid <= 0) return false;
  // Signal 0 checks without sending; EPERM means the process exists under another user.
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

long leftover_pid(const std::string& file_name, const std::string& target) {
  const std::size_t dash = file_name.rfind('-');
  constexpr std::size_t kMarker = 4;  // ".tmp" / ".old" before the dash
  if (dash == std::string::npos || dash < kMarker + 1) return -1;
  const std::string_view marker = std::string_view(file_name).substr(dash - kMarker, kMarker);
  const std::string_view name = std::string_view(file_name).substr(0, dash - kMarker);
  const std::string_view digits = std::string_view(file_name).substr(dash + 1);
  if ((marker != ".tmp" && marker != ".old") || (!target.empty() && name != target)) return -1;
  if (digits.empty() || digits.size() > 9) return -1;  // Linux ids are below 2^22
  long pid = 0;
  for (char ch : digits) {
    if (ch < '0' || ch > '9') return -1;
    pid = pid * 10 + (ch - '0');
  }
  return pid;
}

std::vector<std::string> remove_stale_leftovers(const std::string& dir, const std::string& target) {
  std::vector<std::string> removed;
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? fs::path(".") : fs::path(dir), ec);
  if (ec) return removed;
  for (const fs::directory_entry& entry : it) {
    const long pid = leftover_pid(entry.path().filename().string(), target);
    if (pid < 0 || pid == ::getpid() || process_exists(pid)) continue;
    std::error_code rm;
    fs::remove_all(entry.path(), rm);
    if (!rm) removed.push_back(entry.path().string());
  }
  return removed;
}

}  // namespace sppnet::apps
