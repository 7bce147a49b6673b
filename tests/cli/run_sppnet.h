#pragma once
// Runs the built `sppnet` binary (SPPNET_BINARY, set by CMake per test target) as a user would, for the CLI tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace sppnet::test {

struct RunResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

// A shell command line (stderr merged into the output).
inline RunResult run_shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.output.append(buf.data(), n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

inline RunResult sppnet(const std::string& args) { return run_shell(std::string(SPPNET_BINARY) + " " + args); }

inline bool has_line(const std::string& output, const std::string& line) {
  return output.find("\n" + line + "\n") != std::string::npos || output.rfind(line + "\n", 0) == 0;
}

}  // namespace sppnet::test
