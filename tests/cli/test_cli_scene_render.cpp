// `sppnet scene render` as a user runs it, at tiny sizes: the folder it writes (images, COLMAP model, pose lists,
// render.json), its progress and summary lines, a killed run's leftovers cleared, a re-render over its own output,
// a validation route in place of the test path, and bad input — an unknown preset, an output that is a file or a
// foreign folder, a bad description file, an offset the ellipse cannot take — ending in one `error:` line, status 2
// and nothing written.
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

constexpr const char* kTiny = " --train 4 --test 2 --image-width 160 --image-height 120 --threads 2";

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

TEST_F(CliSceneRender, ValidationRouteReplacesTheTestPathOnly) {
  const RunResult a = sppnet("scene render --preset courtyard -o " + q("test") + kTiny);
  ASSERT_EQ(a.status, 0) << a.output;
  EXPECT_NE(a.output.find("the test path 3 m inside the training path, turned 25°"), std::string::npos) << a.output;
  const RunResult b =
      sppnet("scene render --preset courtyard -o " + q("val") + kTiny + " --test-offset 2 --test-turn -25");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("the test path 2 m inside the training path, turned -25°"), std::string::npos) << b.output;
  std::ifstream in(dir.file("val/render.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["test_path"]["offset"], 2.0);
  EXPECT_EQ(j["test_path"]["turn_deg"], -25.0);
  // The training half is the same render; the route is another, and 2 m from the training path's centre line.
  const auto train_a = synth::io::read_cambridge_list(dir.file("test/dataset_train.txt"));
  const auto train_b = synth::io::read_cambridge_list(dir.file("val/dataset_train.txt"));
  const auto test_a = synth::io::read_cambridge_list(dir.file("test/dataset_test.txt"));
  const auto test_b = synth::io::read_cambridge_list(dir.file("val/dataset_test.txt"));
  ASSERT_EQ(train_a.size(), train_b.size());
  for (std::size_t i = 0; i < train_a.size(); ++i) {
    EXPECT_LT(synth::position_error(train_a[i].pose, train_b[i].pose), 1e-12);
  }
  ASSERT_EQ(test_a.size(), test_b.size());
  for (std::size_t i = 0; i < test_a.size(); ++i) {
    EXPECT_NEAR(synth::position_error(test_a[i].pose, test_b[i].pose), 1.0, 0.2);  // 3 m against 2 m inside
    EXPECT_NEAR(synth::rotation_error_deg(test_a[i].pose, test_b[i].pose), 50.0, 3.0);
  }
  // Offsets the ellipse cannot take are refused before anything is written.
  expect_bad_input(sppnet("scene render --preset courtyard -o " + q("bad") + kTiny + " --test-offset 4"),
                   "--test-offset 4: assets/courtyard.json takes an offset in [0, 3.81");
  expect_bad_input(sppnet("scene render --preset courtyard -o " + q("bad") + kTiny + " --test-turn 200"),
                   "--test-turn 200: expected degrees in [-180, 180]");
  expect_only({"test", "val"});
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
  EXPECT_EQ(sppnet("scene render --preset room -o " + q("out") + " --image-width 2").status, 2);
  // The old spelling, which train's --width (a parameter multiplier) shares, is refused with its new name.
  const RunResult renamed = sppnet("scene render --preset room -o " + q("out") + " --width 160");
  EXPECT_EQ(renamed.status, 2) << renamed.output;
  EXPECT_NE(renamed.output.find("--width: renamed --image-width (pixels"), std::string::npos) << renamed.output;
  EXPECT_FALSE(fs::exists(dir.file("out")));
  expect_only({"file", "mine", "scene.json"});
}

}  // namespace
}  // namespace sppnet::test
