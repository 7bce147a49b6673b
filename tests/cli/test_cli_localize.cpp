// `sppnet localize` as a user runs it: import a tiny 7-Scenes workspace (2 training views, 1 test view), train one
// epoch at a tiny width, localize images; poses are well formed, the JSON and the CSV agree, a workspace image gets
// the pose `sppnet eval` predicts for its view, any other image the same pose every time; bad input is refused.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/synthetic_image.h"
#include "cli_workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

Eigen::Vector3d vec3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

using CliLocalize = CliWorkspace;

TEST_F(CliLocalize, PosesAreWellFormedAndMatchEval) {
  import_seven_scenes();
  train();
  const RunResult r = sppnet("localize " + ws() + " '" + train_image(0) + "' '" + train_image(1) + "' --json --csv " +
                             q("out/poses.csv"));
  ASSERT_NO_FATAL_FAILURE(expect_ran_with_model(r));
  const nlohmann::json j = document(r);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["model"], dir.file("ws/models/model.sppc"));
  EXPECT_EQ(j["config"]["grid"], 16);
  EXPECT_EQ(j["batch"], 2) << "16, lowered to the number of images";
  ASSERT_TRUE(j["images_per_s"].is_number());
  EXPECT_GT(j["images_per_s"].get<double>(), 0);
  EXPECT_TRUE(std::isfinite(j["images_per_s"].get<double>()));
  ASSERT_EQ(j["images"].size(), 2u);

  const Table csv = read_csv(dir.file("out/poses.csv"));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[0], (std::vector<std::string>{"image", "cx", "cy", "cz", "qw", "qx", "qy", "qz"}));

  // What eval predicts for the training views, by name: c (4–6), q (11–14), filled cells (17).
  const RunResult e = sppnet("eval " + ws() + " --views train --csv " + q("out/eval.csv"));
  ASSERT_EQ(e.status, 0) << e.output;
  const Table eval = read_csv(dir.file("out/eval.csv"));
  ASSERT_EQ(eval.size(), 3u);

  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& im = j["images"][i];
    SCOPED_TRACE(im.dump());
    EXPECT_EQ(im["image"], train_image(i));
    EXPECT_EQ(im["name"], TinyDataset::seven_scenes_name(i)) << "the workspace's name for the image";
    EXPECT_EQ(im["workspace_view"], true);
    EXPECT_EQ(im["keypoints"], data.keypoints[i].size()) << "SIFT as import extracted it";
    EXPECT_GT(im["filled_cells"].get<int>(), 0);
    const Eigen::Vector3d c = vec3(im["c"]), t = vec3(im["t"]);
    ASSERT_EQ(im["q"].size(), 4u);
    const Eigen::Quaterniond quat(im["q"][0].get<double>(), im["q"][1].get<double>(), im["q"][2].get<double>(),
                                  im["q"][3].get<double>());
    ASSERT_EQ(im["R"].size(), 3u);
    Eigen::Matrix3d R;
    for (int row = 0; row < 3; ++row) R.row(row) = vec3(im["R"][row]).transpose();
    EXPECT_TRUE(c.allFinite() && t.allFinite() && R.allFinite() && quat.coeffs().allFinite());
    EXPECT_NEAR(quat.norm(), 1, 1e-12);
    EXPECT_GE(quat.w(), 0);
    EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1, 1e-12);
    EXPECT_LT((R - quat.toRotationMatrix()).norm(), 1e-12) << "R is q's world→camera rotation";
    EXPECT_LT((t + R * c).norm(), 1e-12) << "t = −R·c";

    // The CSV holds the JSON's numbers exactly.
    const std::vector<std::string>& row = csv[std::size_t(i) + 1];
    ASSERT_EQ(row.size(), 8u);
    EXPECT_EQ(row[0], train_image(i));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(std::stod(row[std::size_t(k) + 1]), c[k]);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(std::stod(row[std::size_t(k) + 4]), im["q"][k].get<double>());

    const std::vector<std::string>& ev = eval[std::size_t(i) + 1];
    ASSERT_EQ(ev[0], TinyDataset::seven_scenes_name(i));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(ev[std::size_t(k) + 4]), c[k], 1e-4) << "c" << k;
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(std::stod(ev[std::size_t(k) + 11]), im["q"][k].get<double>(), 1e-4) << "q" << k;
    }
    EXPECT_EQ(std::stoi(ev[17]), im["filled_cells"].get<int>());
  }
  for (const fs::directory_entry& f : fs::directory_iterator(dir.file("out"))) {
    EXPECT_EQ(f.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << f.path();
  }
}

TEST_F(CliLocalize, OtherImagesAreDeterministicAndTheTableReads) {
  import_seven_scenes();
  train();
  // The test image under a name the workspace does not know: its file name seeds the encoder.
  fs::create_directories(dir.file("queries"));
  fs::copy_file(dir.file(TinyDataset::seven_scenes_name(2)), dir.file("queries/q.png"));
  const std::string args = "localize " + ws() + " " + q("queries/q.png") + " " + q("queries/q.png") + " --batch 1";
  const RunResult first = sppnet(args + " --json"), again = sppnet(args + " --json");
  ASSERT_EQ(first.status, 0) << first.output;
  ASSERT_EQ(again.status, 0) << again.output;
  const nlohmann::json a = document(first), b = document(again);
  ASSERT_EQ(a["images"].size(), 2u);
  EXPECT_EQ(a["batch"], 1);
  EXPECT_EQ(a["images"][0]["name"], "q.png");
  EXPECT_EQ(a["images"][0]["workspace_view"], false);
  EXPECT_EQ(a["images"][0]["keypoints"], data.keypoints[2].size());
  EXPECT_EQ(a["images"], b["images"]) << "the same image, the same pose, in any run";
  EXPECT_EQ(a["images"][0]["c"], a["images"][1]["c"]) << "and twice in one run";
  EXPECT_EQ(a["images"][0]["q"], a["images"][1]["q"]);

  const RunResult text = sppnet("localize " + ws() + " " + q("queries/q.png") + " --csv " + q("poses.csv"));
  ASSERT_EQ(text.status, 0) << text.output;
  EXPECT_EQ(text.output.find("validation:"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("model: " + dir.file("ws/models/model.sppc")), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("cx          cy          cz        qw"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("  " + dir.file("queries/q.png") + "\n"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("1 image in "), std::string::npos) << text.output;
  EXPECT_NE(text.output.find(" images/s (SIFT "), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("poses: " + dir.file("poses.csv")), std::string::npos) << text.output;
  const Table csv = read_csv(dir.file("poses.csv"));
  ASSERT_EQ(csv.size(), 2u);
  EXPECT_EQ(std::stod(csv[1][1]), a["images"][0]["c"][0].get<double>());
}

TEST_F(CliLocalize, BadImagesAreNamed) {
  import_seven_scenes();
  train();
  const std::string good = "'" + train_image(0) + "'";
  cv::imwrite(dir.file("small.png"), synthetic_image(160, 120, 7));
  expect_bad_input(sppnet("localize " + ws() + " " + good + " " + q("small.png")),
                   dir.file("small.png") + ": expected 320x240 pixels (the camera's size; images are not rescaled), "
                                           "found 160x120");
  expect_bad_input(sppnet("localize " + ws() + " " + q("none.png") + " " + good + " --json"),
                   dir.file("none.png") + ": expected a readable image, found a missing or undecodable file");
  dir.write("junk.png", "not an image");
  expect_bad_input(sppnet("localize " + ws() + " " + q("junk.png")), dir.file("junk.png") + ": expected a readable image");
  expect_bad_input(sppnet("localize " + ws()), "no images given");
  dir.write("file", "");
  expect_bad_input(sppnet("localize " + ws() + " " + good + " --csv " + q("file/poses.csv")),
                   dir.file("file/poses.csv") + ": expected a path through folders, found " + dir.file("file") +
                       " being a file");  // found before SIFT runs
}

TEST_F(CliLocalize, CsvFolderAndNegativeSeedAreRefusedBeforeAnyWork) {
  import_seven_scenes();  // and no model: each error below comes before the model is looked for
  const std::string image = "'" + train_image(0) + "'";
  fs::create_directories(dir.file("poses.csv"));
  expect_bad_input(sppnet("localize " + ws() + " " + image + " --csv " + q("poses.csv")),
                   dir.file("poses.csv") + ": expected a file name to write, found a folder of that name");
  const RunResult seed = sppnet("localize " + ws() + " " + image + " --seed -1");
  EXPECT_EQ(seed.status, 2) << seed.output;
  EXPECT_NE(seed.output.find("non-negative"), std::string::npos) << seed.output;
  EXPECT_EQ(seed.output.find("model"), std::string::npos) << "the seed was taken:\n" << seed.output;
}

TEST_F(CliLocalize, BadModelOrWorkspace) {
  import_seven_scenes();
  const std::string image = "'" + train_image(0) + "'";
  const std::string model = dir.file("ws/models/model.sppc");
  RunResult r = sppnet("localize " + ws() + " " + image);
  expect_bad_input(r, model + ": expected a model file, found none");
  EXPECT_NE(r.output.find("sppnet train"), std::string::npos) << r.output;

  train();
  fs::copy_file(model, dir.file("short.sppc"));
  fs::resize_file(dir.file("short.sppc"), fs::file_size(model) / 2);
  expect_bad_input(sppnet("localize " + ws() + " " + image + " --model " + q("short.sppc") + " --json"),
                   dir.file("short.sppc") + ": ");
  expect_bad_input(sppnet("localize " + q("nowhere") + " " + image), dir.file("nowhere") + ": expected a workspace folder");

  r = sppnet("localize --help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--model", "--batch", "--json", "--csv", "--seed", "--max-features"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace sppnet::test
