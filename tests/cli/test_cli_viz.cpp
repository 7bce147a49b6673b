// `sppnet viz` as a user runs it: import a tiny 7-Scenes workspace, train one epoch at a tiny width, draw the
// feature-contribution map of a training image: the PNG decodes at the image's size plus the legend strip, the
// kept keypoints' units and the empty cells' add up to the model's units per view, the top list is sorted; bad
// input is refused with one error line.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/synthetic_image.h"
#include "cli_workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kStrip = 40;  // apps/report/contribution_plot.h: kStripHeight

using CliViz = CliWorkspace;

TEST_F(CliViz, MapAndUnitsAddUp) {
  import_seven_scenes();
  train();
  const RunResult r = sppnet("viz " + ws() + " '" + train_image(0) + "' -o " + q("out/map.png") + " --json --grid-lines");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("validation:"), std::string::npos) << r.output;
  const nlohmann::json j = document(r);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["name"], TinyDataset::seven_scenes_name(0));
  EXPECT_EQ(j["workspace_view"], true);
  EXPECT_EQ(j["keypoint_count"], data.keypoints[0].size());

  const cv::Mat map = cv::imread(dir.file("out/map.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat image = cv::imread(train_image(0), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(map.empty());
  EXPECT_EQ(map.cols, image.cols);
  EXPECT_EQ(map.rows, image.rows + kStrip);
  EXPECT_EQ(map.channels(), 3);
  EXPECT_EQ(j["width"], map.cols);
  EXPECT_EQ(j["height"], map.rows);
  for (const fs::directory_entry& f : fs::directory_iterator(dir.file("out"))) {
    EXPECT_EQ(f.path().filename(), "map.png") << "temporary file left: " << f.path();
  }

  // Kept keypoints: one per filled cell; with the empty cells they win every unit.
  const nlohmann::json& kept = j["keypoints"];
  EXPECT_EQ(kept.size(), j["kept_count"].get<std::size_t>());
  EXPECT_EQ(kept.size(), j["filled_cells"].get<std::size_t>());
  EXPECT_GT(kept.size(), 0u);
  long long sum = 0;
  for (const nlohmann::json& k : kept) {
    for (const char* key : {"x", "y", "scale", "units", "index"}) ASSERT_TRUE(k.contains(key)) << k.dump();
    EXPECT_GE(k["units"].get<int>(), 0);
    sum += k["units"].get<long long>();
  }
  EXPECT_EQ(sum, j["kept_units"].get<long long>());
  EXPECT_GT(j["units_per_view"].get<long long>(), 0);
  EXPECT_EQ(sum + j["empty_cell_units"].get<long long>(), j["units_per_view"].get<long long>());
  EXPECT_NEAR(j["empty_cell_share"].get<double>(),
              j["empty_cell_units"].get<double>() / j["units_per_view"].get<double>(), 1e-12);

  // The top list: at most 10, most units first, the largest of all first.
  const nlohmann::json& top = j["top"];
  ASSERT_EQ(top.size(), std::min<std::size_t>(10, kept.size()));
  for (std::size_t i = 1; i < top.size(); ++i) EXPECT_GE(top[i - 1]["units"], top[i]["units"]) << i;
  int best = 0;
  for (const nlohmann::json& k : kept) best = std::max(best, k["units"].get<int>());
  EXPECT_EQ(top[0]["units"], best);

  // The text summary says the same.
  const RunResult text = sppnet("viz " + ws() + " '" + train_image(0) + "' -o " + q("out/map.jpg"));
  ASSERT_EQ(text.status, 0) << text.output;
  EXPECT_NE(text.output.find("keypoints: " + std::to_string(data.keypoints[0].size()) + ", kept: " +
                             std::to_string(kept.size())),
            std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("units: " + std::to_string(j["units_per_view"].get<long long>()) + " in all"),
            std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("top 10 keypoints by units:"), std::string::npos) << text.output;
  EXPECT_FALSE(cv::imread(dir.file("out/map.jpg")).empty());
}

TEST_F(CliViz, OutputAndSeedAreCheckedBeforeAnyWork) {
  import_seven_scenes();  // and no model: each error below comes before the model is looked for
  const std::string image = "'" + train_image(0) + "'";
  fs::create_directories(dir.file("maps.png"));
  expect_bad_input(sppnet("viz " + ws() + " " + image + " -o " + q("maps.png")),
                   dir.file("maps.png") + ": expected a file name to write, found a folder of that name");
  dir.write("plain", "a file, not a folder\n");
  expect_bad_input(sppnet("viz " + ws() + " " + image + " -o " + q("plain/m.png")),
                   dir.file("plain/m.png") + ": expected a path through folders, found " + dir.file("plain") +
                       " being a file");
  const RunResult seed = sppnet("viz " + ws() + " " + image + " -o " + q("m.png") + " --seed -1");
  EXPECT_EQ(seed.status, 2) << seed.output;
  EXPECT_NE(seed.output.find("--seed"), std::string::npos) << seed.output;
  EXPECT_NE(seed.output.find("non-negative"), std::string::npos) << seed.output;
  EXPECT_EQ(seed.output.find("model"), std::string::npos) << "the seed was taken:\n" << seed.output;
}

TEST_F(CliViz, BadInput) {
  import_seven_scenes();
  const std::string image = "'" + train_image(0) + "'";
  expect_bad_input(sppnet("viz " + ws() + " " + image + " -o " + q("m.png")),
                   dir.file("ws/models/model.sppc") + ": expected a model file, found none");
  train();
  expect_bad_input(sppnet("viz " + q("nowhere") + " " + image + " -o " + q("m.png")),
                   dir.file("nowhere") + ": expected a workspace folder");
  expect_bad_input(sppnet("viz " + ws() + " " + image + " --model " + q("none.sppc") + " -o " + q("m.png")),
                   dir.file("none.sppc") + ": ");
  expect_bad_input(sppnet("viz " + ws() + " " + q("none.png") + " -o " + q("m.png")),
                   dir.file("none.png") + ": expected a readable image");
  cv::imwrite(dir.file("small.png"), synthetic_image(160, 120, 7));
  expect_bad_input(sppnet("viz " + ws() + " " + q("small.png") + " -o " + q("m.png")),
                   dir.file("small.png") + ": expected 320x240 pixels (the camera's size; images are not rescaled), "
                                           "found 160x120");
  expect_bad_input(sppnet("viz " + ws() + " " + image), "no output image given");
  expect_bad_input(sppnet("viz " + ws() + " " + image + " -o " + q("m.xyz") + " --json"),
                   dir.file("m.xyz") + ": expected an image name whose extension OpenCV can write");
  expect_bad_input(sppnet("viz " + ws() + " " + image + " -o " + q("m")), dir.file("m") + ": expected an image name");
  EXPECT_FALSE(fs::exists(dir.file("m.png")));

  const RunResult help = sppnet("viz --help");
  EXPECT_EQ(help.status, 0);
  for (const char* flag : {"--model", "--json", "--seed", "--grid-lines", "-o", "--max-features"}) {
    EXPECT_NE(help.output.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace sppnet::test
