#pragma once
// What the CLI tests of the verbs that predict (`eval`, `localize`) share: a tiny 7-Scenes workspace (2 training
// views, 1 test view) imported by the real binary, one epoch of training at a tiny width, and the CSV reader.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../synth/temp_dir.h"
#include "run_sppnet.h"
#include "tiny_dataset.h"

namespace sppnet::test {

using Table = std::vector<std::vector<std::string>>;

// The tests' names and paths carry no commas or quotes, so a plain split reads the CSV.
inline Table read_csv(const std::string& path) {
  Table rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

class CliWorkspace : public ::testing::Test {
 protected:
  TempDir dir;
  TinyDataset data{dir.path()};
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }
  std::string ws() const { return q("ws"); }
  void import_seven_scenes() {
    data.write_seven_scenes(dir.file("model"));
    const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + ws() + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  void train() {
    const RunResult r = sppnet("train " + ws() + " --width 0.0625 --batch 2 --epochs 1 --seed 5");
    ASSERT_EQ(r.status, 0) << r.output;
  }
};

}  // namespace sppnet::test
