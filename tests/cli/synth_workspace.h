#pragma once
// What the CLI tests of `synth` and of its shards share: the tiny dataset imported into WS/ws by the real binary,
// copied to WS/sharded, and one `synth` run on ws (the one-process views the shards must give back).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "tests/cli/cli_workspace.h"
#include "tests/cli/run_sppnet.h"
#include "tests/cli/tiny_dataset.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {

inline std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class SynthWorkspace : public ::testing::Test {
 protected:
  TempDir dir;
  TinyDataset data{dir.path()};
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }
  std::string views(const std::string& ws) const { return bytes_of(dir.file(ws + "/synth.views")); }
  static constexpr const char* kSynth = " --per-pose 40 --seed 4 --threads 1";
  void SetUp() override {
    data.write_colmap_text(dir.file("model"));
    const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + q("ws") + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
    std::filesystem::copy(dir.file("ws"), dir.file("sharded"), std::filesystem::copy_options::recursive);
    const RunResult one = sppnet("synth " + q("ws") + kSynth);
    ASSERT_EQ(one.status, 0) << one.output;
    ASSERT_GT(views("ws").size(), 100u);
  }
};

}  // namespace sppnet::test
