#pragma once
// A fresh folder per test for the files a test writes, removed afterwards.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>
#include <unistd.h>

#include "synth/core/format_error.h"

namespace sppnet::test {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / ("sppnet_" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

  std::string write(const std::string& name, std::string_view content) const {
    const std::string p = file(name);
    std::ofstream out(p, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    return p;
  }

 private:
  std::filesystem::path path_;
};

// Runs `f`, expects a FormatError and returns it so the test can check what it names.
template <typename F>
synth::FormatError expect_format_error(F&& f) {
  try {
    f();
  } catch (const synth::FormatError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a FormatError, got another exception: " << e.what();
    return synth::FormatError("", "", "", "");
  }
  ADD_FAILURE() << "expected a FormatError, nothing was thrown";
  return synth::FormatError("", "", "", "");
}

}  // namespace sppnet::test
