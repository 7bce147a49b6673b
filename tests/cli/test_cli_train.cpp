// `sppnet train` as a user runs it: import a tiny workspace, train two epochs, resume for a third; the parameter
// count comes first, one line per epoch, the model and the CSV land in the workspace; bad resumes are refused.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "../synth/temp_dir.h"
#include "run_sppnet.h"
#include "tiny_dataset.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

long lines_of(const std::string& path) {
  std::ifstream in(path);
  return std::count(std::istreambuf_iterator<char>(in), {}, '\n');
}

class CliTrain : public ::testing::Test {
 protected:
  TempDir dir;
  TinyDataset data{dir.path()};
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }
  std::string ws() const { return q("ws"); }
  void SetUp() override {
    data.write_colmap_text(dir.file("model"));
    const RunResult r = sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + ws() + " --threads 2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static constexpr const char* kTiny = " --grid 16 --width 0.0625 --batch 2";
};

TEST_F(CliTrain, TrainsThenResumes) {
  const RunResult r = sppnet("train " + ws() + kTiny + " --epochs 2 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.rfind("parameters: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("epoch 1/2  loss "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("epoch 2/2  loss "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "no progress bar when stdout is not a terminal";
  const std::string model = dir.file("ws/models/model.sppc"), csv = dir.file("ws/reports/train.csv");
  EXPECT_TRUE(fs::exists(model));
  EXPECT_EQ(lines_of(csv), 3);  // header + 2 epochs

  const RunResult more = sppnet("train " + ws() + kTiny + " --epochs 3 --resume");
  ASSERT_EQ(more.status, 0) << more.output;
  EXPECT_EQ(more.output.find("epoch 2/3"), std::string::npos) << more.output;
  EXPECT_NE(more.output.find("epoch 3/3  loss "), std::string::npos) << more.output;
  EXPECT_EQ(lines_of(csv), 4);
}

TEST_F(CliTrain, ModelPathAndBadResumes) {
  const std::string model = dir.file("elsewhere.sppc");
  RunResult r = sppnet("train " + ws() + kTiny + " --epochs 1 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model), std::string::npos) << r.output;

  ASSERT_EQ(sppnet("train " + ws() + kTiny + " --epochs 1 -o " + q("elsewhere.sppc")).status, 0);
  EXPECT_TRUE(fs::exists(model));
  r = sppnet("train " + ws() + kTiny + " --pooling single --epochs 2 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pooling single"), std::string::npos) << r.output;

  dir.write("elsewhere.sppc", "not a model");
  r = sppnet("train " + ws() + kTiny + " --epochs 2 --resume -o " + q("elsewhere.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("magic SPPC"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sppnet::test
