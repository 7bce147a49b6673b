// `sppnet eval` as a user runs it: import a tiny 7-Scenes workspace (2 training views, 1 test view), train one
// epoch at a tiny width, evaluate; the JSON, the per-frame CSV and the CDF plot agree; bad input is refused.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_workspace.h"
#include "synth/workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kColumns = 18, kPosition = 15, kRotation = 16, kFilled = 17;

using CliEval = CliWorkspace;

TEST_F(CliEval, JsonCsvAndPlotAgree) {
  import_seven_scenes();
  train();
  const RunResult r = sppnet("eval " + ws() + " --json");
  ASSERT_NO_FATAL_FAILURE(expect_ran_with_model(r));
  const nlohmann::json j = document(r);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["views"], 1);
  EXPECT_EQ(j["view_set"], "test");
  EXPECT_EQ(j["model"], dir.file("ws/models/model.sppc"));
  EXPECT_EQ(j["config"]["grid"], 16);
  EXPECT_EQ(j["batch"], 1) << "lowered to the number of views";
  for (const char* key : {"median_position_m", "median_rotation_deg", "mean_position_m", "mean_rotation_deg",
                          "views_per_s"}) {
    ASSERT_TRUE(j[key].is_number()) << key << " in " << j.dump();
    EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
    EXPECT_GE(j[key].get<double>(), 0) << key;
  }
  ASSERT_EQ(j["accuracy"].size(), 3u);
  EXPECT_EQ(j["accuracy"][0]["position_m"], 0.25);
  EXPECT_EQ(j["accuracy"][0]["rotation_deg"], 2);
  EXPECT_EQ(j["accuracy"][2]["position_m"], 5);

  const Table csv = read_csv(dir.file("ws/reports/eval.csv"));
  ASSERT_EQ(csv.size(), 2u);  // header + the test view
  EXPECT_EQ(csv[0][0], "name");
  EXPECT_EQ(csv[0][kPosition], "position_error_m");
  const std::vector<std::string>& row = csv[1];
  ASSERT_EQ(row.size(), std::size_t(kColumns));
  EXPECT_EQ(row[0], TinyDataset::seven_scenes_name(2));
  // The CSV holds numbers that read back exactly: its error is the JSON's median, its true centre the workspace's,
  // and the errors follow from its poses.
  EXPECT_EQ(std::stod(row[kPosition]), j["median_position_m"].get<double>());
  EXPECT_EQ(std::stod(row[kRotation]), j["median_rotation_deg"].get<double>());
  const synth::View& truth = synth::read_workspace(dir.file("ws")).test.at(0);
  auto num = [&](int col) { return std::stod(row[std::size_t(col)]); };
  EXPECT_EQ(Eigen::Vector3d(num(1), num(2), num(3)), truth.pose.c);
  EXPECT_NEAR((Eigen::Vector3d(num(1), num(2), num(3)) - Eigen::Vector3d(num(4), num(5), num(6))).norm(),
              num(kPosition), 1e-12);
  const double dot = std::abs(num(7) * num(11) + num(8) * num(12) + num(9) * num(13) + num(10) * num(14));
  EXPECT_NEAR(2 * std::acos(std::min(dot, 1.0)) * 180 / M_PI, num(kRotation), 1e-6);
  EXPECT_GT(std::stoi(row[kFilled]), 0);
  EXPECT_EQ(j["accuracy"][2]["fraction"], num(kPosition) <= 5 && num(kRotation) <= 10 ? 1.0 : 0.0);

  const std::string svg = dir.file("ws/reports/eval_cdf.svg");
  ASSERT_TRUE(fs::exists(svg));
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_NE(text.find("position error CDF"), std::string::npos);
  EXPECT_NE(text.find("rotation error CDF"), std::string::npos);
  for (const fs::directory_entry& e : fs::directory_iterator(dir.file("ws/reports"))) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << e.path();
  }
}

TEST_F(CliEval, TrainingViewsTableAndCsvPath) {
  import_seven_scenes();
  train();
  const RunResult r = sppnet("eval " + ws() + " --views train --batch 1 --csv " + q("out/train.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("validation:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train views: 2, batch 1 on "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("position error (m)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  0.25 m, 2 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  5 m, 10 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" views/s (batch 1, after a warm-up batch)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("CDF plot: " + dir.file("out/train_cdf.svg")), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("out/train_cdf.svg")));
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval.csv")));

  const Table csv = read_csv(dir.file("out/train.csv"));
  ASSERT_EQ(csv.size(), 3u);  // header + 2 training views
  // An even count: the median is the mean of both errors.
  char median[32];
  std::snprintf(median, sizeof median, "%12.4f",
                (std::stod(csv[1][kPosition]) + std::stod(csv[2][kPosition])) / 2);
  EXPECT_NE(r.output.find("position error (m)     " + std::string(median)), std::string::npos)
      << median << "\n" << r.output;
}

TEST_F(CliEval, MissingOrBadModel) {
  import_seven_scenes();
  const std::string model = dir.file("ws/models/model.sppc");
  RunResult r = sppnet("eval " + ws());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + model + ": expected a model file"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sppnet train"), std::string::npos) << r.output;

  train();
  fs::copy_file(model, dir.file("short.sppc"));
  fs::resize_file(dir.file("short.sppc"), fs::file_size(model) / 2);
  r = sppnet("eval " + ws() + " --model " + q("short.sppc"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("short.sppc") + ": "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval.csv"))) << "no report from a bad model";

  dir.write("junk.sppc", "not a model");
  r = sppnet("eval " + ws() + " --model " + q("junk.sppc") + " --json");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("junk.sppc") + ": expected an SPP-Net checkpoint (magic SPPC)"),
            std::string::npos)
      << r.output;
}

TEST_F(CliEval, NoTestViewsOrNoWorkspace) {
  data.write_colmap_text(dir.file("model"));  // no test list: every view trains
  ASSERT_EQ(sppnet("import colmap " + q("model") + " --images " + q("") + " -o " + ws() + " --threads 2").status, 0);
  RunResult r = sppnet("eval " + ws());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("ws") + ": expected test views to evaluate, found none"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--views train"), std::string::npos) << r.output;

  r = sppnet("eval " + q("nowhere"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("nowhere") + ": expected a workspace folder"), std::string::npos)
      << r.output;

  r = sppnet("eval --help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--model", "--views", "--batch", "--json", "--csv"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace sppnet::test
