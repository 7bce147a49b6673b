#pragma once
// What the CLI tests of the verbs share: a tiny 7-Scenes workspace (2 training views, 1 test view) or COLMAP one
// (3 and 1) imported by the real binary, one epoch of training at a tiny width, the CSV reader, the
// --json document and the check of a bad-input error.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"
#include "run_sppnet.h"
#include "tiny_dataset.h"

namespace sppnet::test {

using Table = std::vector<std::vector<std::string>>;

// The JSON document of a --json run; stdout and stderr are merged here, the model line (stderr) comes first.
inline nlohmann::json document(const RunResult& r) {
  const std::size_t brace = r.output.find('{');
  if (brace == std::string::npos) return nullptr;
  return nlohmann::json::parse(r.output.substr(brace));
}

inline std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Exit status 2 and exactly one error line, which contains `message`.
inline void expect_bad_input(const RunResult& r, const std::string& message) {
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(count(r.output, "error: "), 1u) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("error: " + message), std::string::npos) << r.output;
}

// The tests' names and paths carry no commas or quotes, so a plain split reads the CSV.
inline Table read_csv(const std::string& path) {
  Table rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");  // getline drops a last, empty field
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
  // A training image of the workspace, where the dataset holds it.
  std::string train_image(int i) const { return dir.file(TinyDataset::seven_scenes_name(i)); }
  void import_seven_scenes() {
    data.write_seven_scenes(dir.file("model"));
    const RunResult r = sppnet("import 7scenes " + q("") + " --model " + q("model") + " -o " + ws() + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  // The tiny COLMAP text model (3 training views, 1 test view) imported as WS.
  void import_colmap() {
    data.write_colmap_text(dir.file("model"));
    const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + ws() + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  void train() {
    const RunResult r = sppnet("train " + ws() + " --width 0.0625 --batch 2 --epochs 1 --seed 5");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  // A successful run of a predicting verb on the trained model: no validation message, the model line first.
  void expect_ran_with_model(const RunResult& r) const {
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("validation:"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.rfind("model: " + dir.file("ws/models/model.sppc") + " (grid 16, width 0.0625", 0), 0u)
        << r.output;
  }
};

}  // namespace sppnet::test
