// `sppnet scene render` as a user runs it, at tiny sizes: the folder it writes (images, COLMAP model, pose lists,
// render.json), its progress and summary lines, a killed run's leftovers cleared, a re-render over its own output,
// and bad input — an unknown preset, an output that is a file or a foreign folder, a bad description file — ending
// in one `error:` line, status 2 and nothing written.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_workspace.h"
#include "synth/io/cambridge.h"
#include "synth/io/colmap_model.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

class CliSceneRender : public ::testing::Test {
 protected:
  TempDir dir;
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }
  // Nothing but `keep` beside the outputs: no temporary or moved-aside folders.
  void expect_only(const std::vector<std::string>& keep) const {
    for (const auto& e : fs::directory_iterator(dir.path())) {
      EXPECT_NE(std::find(keep.begin(), keep.end(), e.path().filename().string()), keep.end()) << e.path();
    }
  }
};

constexpr const char* kTiny = " --train 4 --test 2 --width 160 --height 120 --threads 2";

TEST_F(CliSceneRender, WritesTheLayoutTheMapBuilderReads) {
  // What a killed render leaves behind (its process long gone) is cleared.
  fs::create_directories(dir.file("place.tmp-999999/images"));
  const RunResult r = sppnet("scene render --preset courtyard -o " + q("place") + kTiny + " --seed 4");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("courtyard (outdoor)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train 4/4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("test 2/2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rendered 4 train + 2 test frames"), std::string::npos) << r.output;

  const std::string out = dir.file("place");
  for (const char* f : {"images/train/frame-00000.png", "images/train/frame-00003.png", "images/test/frame-00001.png",
                        "sparse/cameras.txt", "sparse/images.txt", "sparse/points3D.txt", "dataset_train.txt",
                        "dataset_test.txt", "render.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f;
  }
  EXPECT_FALSE(fs::exists(out + "/images/train/frame-00004.png"));
  const synth::Map map = synth::io::read_colmap(out + "/sparse");
  ASSERT_EQ(map.views.size(), 6u);
  EXPECT_EQ(map.views[4].name, "test/frame-00000.png");
  EXPECT_EQ(map.views[0].intrinsics.width, 160);
  EXPECT_DOUBLE_EQ(map.views[0].intrinsics.fx, 525.0 / 4);
  // The lists and the model agree on every pose.
  const auto train = synth::io::read_cambridge_list(out + "/dataset_train.txt");
  ASSERT_EQ(train.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(train[i].name, "images/" + map.views[i].name);
    EXPECT_LT(synth::position_error(train[i].pose, map.views[i].pose), 1e-12);
    EXPECT_LT(synth::rotation_error_deg(train[i].pose, map.views[i].pose), 1e-6);
  }
  std::ifstream in(out + "/render.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["preset"], "courtyard");
  EXPECT_EQ(j["kind"], "outdoor");
  EXPECT_EQ(j["seed"], 4);
  EXPECT_EQ(j["train"], 4);
  EXPECT_EQ(j["test"], 2);

  // Rendering again over its own output replaces it.
  const RunResult again = sppnet("scene render --preset room -o " + q("place") + kTiny);
  ASSERT_EQ(again.status, 0) << again.output;
  std::ifstream in2(out + "/render.json");
  EXPECT_EQ(nlohmann::json::parse(in2)["kind"], "indoor");
  expect_only({"place"});
}

TEST_F(CliSceneRender, BadInputIsOneErrorLine) {
  expect_bad_input(sppnet("scene render --preset castle -o " + q("out") + kTiny), "unknown preset 'castle'");
  dir.write("file", "x");
  expect_bad_input(sppnet("scene render --preset room -o " + q("file") + kTiny), dir.file("file"));
  fs::create_directories(dir.file("mine"));
  dir.write("mine/keep.txt", "mine");
  expect_bad_input(sppnet("scene render --preset room -o " + q("mine") + kTiny), dir.file("mine"));
  EXPECT_TRUE(fs::exists(dir.file("mine/keep.txt")));
  dir.write("scene.json", R"({"name": "x", "kind": "outside"})");
  expect_bad_input(sppnet("scene render --scene " + q("scene.json") + " -o " + q("out") + kTiny),
                   dir.file("scene.json") + ": kind");
  expect_bad_input(sppnet("scene render --scene " + q("missing.json") + " -o " + q("out") + kTiny),
                   dir.file("missing.json"));
  // CLI11 refuses these itself (status 2 too).
  EXPECT_EQ(sppnet("scene render --preset room").status, 2);
  EXPECT_EQ(sppnet("scene render --preset room -o " + q("out") + " --width 2").status, 2);
  expect_only({"file", "mine", "scene.json"});
}

}  // namespace
}  // namespace sppnet::test
