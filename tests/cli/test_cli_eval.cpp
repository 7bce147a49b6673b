// `sppnet eval` as a user runs it: import a tiny 7-Scenes workspace (2 training views, 1 test view), train one
// epoch at a tiny width, evaluate one model or several and the PnP baseline; the JSON, the per-frame CSVs and the
// CDF plot agree; bad input is refused before anything is written.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/pnp_test_scene.h"
#include "apps/eval.h"
#include "cli_workspace.h"
#include "synth/io/workspace.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kColumns = 21, kPosition = 15, kRotation = 16, kFilled = 17, kCameraX = 18;

using CliEval = CliWorkspace;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A report path that is not a regular file is refused before any model predicts; nothing is written beside it.
TEST_F(CliEval, AReportPathThatIsAFifoIsRefusedBeforeAnyWork) {
  import_seven_scenes();
  train();
  const std::string fifo = dir.file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = sppnet("eval " + ws() + " --baseline pnp --csv " + q("pipe"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + fifo + ": expected a regular file to write (or a new name), found a FIFO"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_FALSE(fs::exists(dir.file("pipe_cdf.svg")));
  EXPECT_FALSE(fs::exists(dir.file("pipe_pnp.csv")));
}

TEST_F(CliEval, JsonCsvAndPlotAgree) {
  import_seven_scenes();
  train();
  const RunResult r = sppnet("eval " + ws() + " --json");
  ASSERT_NO_FATAL_FAILURE(expect_ran_with_model(r));
  const nlohmann::json doc = document(r);
  ASSERT_TRUE(doc.is_object()) << r.output;
  EXPECT_EQ(doc["views"], 1);
  EXPECT_EQ(doc["view_set"], "test");
  EXPECT_FALSE(doc.contains("baseline")) << "only when asked";
  ASSERT_EQ(doc["models"].size(), 1u) << doc.dump();
  const nlohmann::json& j = doc["models"][0];
  EXPECT_EQ(j["name"], "model");
  EXPECT_EQ(j["model"], dir.file("ws/models/model.sppc"));
  EXPECT_EQ(j["config"]["grid"], 16);
  EXPECT_EQ(j["batch"], 1) << "lowered to the number of views";
  EXPECT_EQ(j["csv"], dir.file("ws/reports/eval.csv"));
  EXPECT_EQ(doc["svg"], dir.file("ws/reports/eval_cdf.svg"));
  for (const char* key : {"median_m", "median_deg", "mean_m", "mean_deg", "views_per_s"}) {
    ASSERT_TRUE(j[key].is_number()) << key << " in " << j.dump();
    EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
    EXPECT_GE(j[key].get<double>(), 0) << key;
  }
  ASSERT_EQ(j["accuracy"].size(), 3u);
  EXPECT_EQ(j["accuracy"][0]["position_m"], 0.25);
  EXPECT_EQ(j["accuracy"][0]["rotation_deg"], 2);
  EXPECT_EQ(j["accuracy"][2]["position_m"], 5);
  ASSERT_EQ(j["acc"].size(), 3u) << j.dump();
  EXPECT_EQ(j["acc"]["5m_10deg"], j["accuracy"][2]["fraction"]);

  const Table csv = read_csv(dir.file("ws/reports/eval.csv"));
  ASSERT_EQ(csv.size(), 2u);  // header + the test view
  EXPECT_EQ(csv[0][0], "name");
  EXPECT_EQ(csv[0][kPosition], "position_error_m");
  const std::vector<std::string>& row = csv[1];
  ASSERT_EQ(row.size(), std::size_t(kColumns));
  EXPECT_EQ(row[0], TinyDataset::seven_scenes_name(2));
  // The CSV holds numbers that read back exactly: its error is the JSON's median, its true centre the workspace's,
  // and the errors follow from its poses.
  EXPECT_EQ(std::stod(row[kPosition]), j["median_m"].get<double>());
  EXPECT_EQ(std::stod(row[kRotation]), j["median_deg"].get<double>());
  const synth::View& truth = synth::read_workspace(dir.file("ws")).test.at(0);
  auto num = [&](int col) { return std::stod(row[std::size_t(col)]); };
  EXPECT_EQ(Eigen::Vector3d(num(1), num(2), num(3)), truth.pose.c);
  EXPECT_NEAR((Eigen::Vector3d(num(1), num(2), num(3)) - Eigen::Vector3d(num(4), num(5), num(6))).norm(),
              num(kPosition), 1e-12);
  const double dot = std::abs(num(7) * num(11) + num(8) * num(12) + num(9) * num(13) + num(10) * num(14));
  EXPECT_NEAR(2 * std::acos(std::min(dot, 1.0)) * 180 / M_PI, num(kRotation), 1e-6);
  EXPECT_GT(std::stoi(row[kFilled]), 0);
  EXPECT_EQ(j["accuracy"][2]["fraction"], num(kPosition) <= 5 && num(kRotation) <= 10 ? 1.0 : 0.0);
  // The error in the true camera's axes: R (ĉ − c), of the same length as the position error; with one view its
  // median |·| and mean are its own.
  EXPECT_EQ(csv[0][kCameraX], "error_camera_x_m");
  const Eigen::Vector3d in_camera(num(kCameraX), num(kCameraX + 1), num(kCameraX + 2));
  const Eigen::Vector3d want = truth.pose.rotation() * (Eigen::Vector3d(num(4), num(5), num(6)) - truth.pose.c);
  EXPECT_LE((in_camera - want).norm(), 1e-12);
  EXPECT_NEAR(in_camera.norm(), num(kPosition), 1e-12);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(j["camera_axes_m"]["median_abs"][axis].get<double>(), std::abs(in_camera[axis]), 1e-12) << axis;
    EXPECT_NEAR(j["camera_axes_m"]["mean"][axis].get<double>(), in_camera[axis], 1e-12) << axis;
  }

  const std::string svg = dir.file("ws/reports/eval_cdf.svg");
  ASSERT_TRUE(fs::exists(svg));
  const std::string text = read_text(svg);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_NE(text.find("position error CDF"), std::string::npos);
  EXPECT_NE(text.find("rotation error CDF"), std::string::npos);
  EXPECT_EQ(count(text, "<polyline class=\"cdf\""), 2u) << "one curve per panel";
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
  EXPECT_NE(r.output.find("0.25 m, 2 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("5 m, 10 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("views/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("batch 1 (views/s after a warm-up batch); per-frame errors: " + dir.file("out/train.csv")),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("CDF plot: " + dir.file("out/train_cdf.svg")), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("out/train_cdf.svg")));
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval.csv")));

  const Table csv = read_csv(dir.file("out/train.csv"));
  ASSERT_EQ(csv.size(), 3u);  // header + 2 training views
  // An even count: the median is the mean of both errors; the model's row starts with its name and the median.
  char median[32];
  std::snprintf(median, sizeof median, "%10.4f", (std::stod(csv[1][kPosition]) + std::stod(csv[2][kPosition])) / 2);
  EXPECT_NE(r.output.find("\nmodel            " + std::string(median)), std::string::npos) << median << "\n"
                                                                                           << r.output;
}

// Three models (two copies of one, one of another grid) and the baseline in one run: a row, a CSV and a curve each.
TEST_F(CliEval, SeveralModelsAndTheBaseline) {
  import_seven_scenes();
  train();
  fs::copy_file(dir.file("ws/models/model.sppc"), dir.file("copy.sppc"));
  ASSERT_EQ(sppnet("train " + ws() + " --grid 32 --width 0.0625 --batch 2 --epochs 1 --seed 5 -o " + q("g32.sppc"))
                .status,
            0);
  const RunResult r = sppnet("eval " + ws() + " --model " + q("ws/models/model.sppc") + " --model " + q("copy.sppc") +
                             " --model " + q("g32.sppc") + " --baseline pnp --json");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("validation:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("note: the model's grid 32 is used; the workspace's is 16"), std::string::npos) << "the other grid is said: " << r.output;
  const nlohmann::json doc = document(r);
  ASSERT_TRUE(doc.is_object()) << r.output;
  ASSERT_EQ(doc["models"].size(), 3u) << doc.dump(2);
  const nlohmann::json &a = doc["models"][0], &b = doc["models"][1], &g = doc["models"][2];
  EXPECT_EQ(a["name"], "model");
  EXPECT_EQ(b["name"], "copy");
  EXPECT_EQ(g["name"], "g32");
  EXPECT_EQ(g["config"]["grid"], 32);
  for (const char* key : {"median_m", "median_deg", "mean_m", "mean_deg", "acc"}) {
    EXPECT_EQ(a[key], b[key]) << key << ": the same weights give the same poses";
  }
  EXPECT_EQ(a["csv"], dir.file("ws/reports/eval_model.csv"));
  EXPECT_EQ(b["csv"], dir.file("ws/reports/eval_copy.csv"));
  EXPECT_EQ(g["csv"], dir.file("ws/reports/eval_g32.csv"));
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval.csv"))) << "several models: each CSV is named after its model";
  EXPECT_EQ(read_csv(a["csv"]), read_csv(b["csv"]));

  ASSERT_TRUE(doc["baseline"].is_object()) << doc.dump(2);
  const nlohmann::json& p = doc["baseline"];
  EXPECT_EQ(p["name"], "pnp");
  EXPECT_EQ(p["views"], 1);
  EXPECT_EQ(p["localized"].get<int>() + p["failures"].get<int>(), 1);
  EXPECT_EQ(p["settings"]["ratio"], 0.8);
  EXPECT_EQ(p["settings"]["min_inliers"], 12);
  EXPECT_GT(p["map_descriptors"].get<int>(), 0);
  ASSERT_EQ(p["acc"].size(), 3u);
  EXPECT_EQ(p["csv"], dir.file("ws/reports/eval_pnp.csv"));
  const Table pnp = read_csv(p["csv"]);
  ASSERT_EQ(pnp.size(), 2u);
  ASSERT_EQ(pnp[0].size(), 23u);
  EXPECT_EQ(pnp[0][17], "localized");
  EXPECT_EQ(pnp[0][18], "matches");
  EXPECT_EQ(pnp[0][19], "inliers");
  ASSERT_EQ(pnp[1].size(), 23u) << "empty estimate fields are still fields";
  EXPECT_EQ(pnp[1][0], TinyDataset::seven_scenes_name(2));
  EXPECT_EQ(std::stod(pnp[1][18]), p["matches_per_view"]["median"].get<double>());
  EXPECT_EQ(std::stod(pnp[1][19]), p["inliers_per_view"]["median"].get<double>());
  if (p["failures"] == 1) {  // infinitely wrong: no finite median, no accuracy
    EXPECT_EQ(pnp[1][17], "0");
    EXPECT_EQ(pnp[1][15], "inf");
    EXPECT_TRUE(p["median_m"].is_null()) << p.dump();
    EXPECT_EQ(p["acc"]["5m_10deg"], 0.0);
  } else {
    EXPECT_EQ(pnp[1][17], "1");
    EXPECT_GE(std::stoi(pnp[1][19]), 12);
    EXPECT_EQ(std::stod(pnp[1][15]), p["median_m"].get<double>());
  }

  ASSERT_EQ(doc["svg"], dir.file("ws/reports/eval_cdf.svg"));
  const std::string svg = read_text(doc["svg"]);
  EXPECT_EQ(count(svg, "<polyline class=\"cdf\""), 8u) << "four curves in each of two panels";
  for (const char* name : {"model", "copy", "g32", "pnp"}) {
    EXPECT_EQ(count(svg, "class=\"legend-label\">" + std::string(name) + "</text>"), 2u) << name;
  }

  // The table: a row per model and one for the baseline, which says how it counts failures.
  const RunResult t = sppnet("eval " + ws() + " --model " + q("copy.sppc") + " --baseline pnp");
  ASSERT_EQ(t.status, 0) << t.output;
  EXPECT_NE(t.output.find("\ncopy  "), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("\npnp  "), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("counted with infinite errors"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("per-frame errors: " + dir.file("ws/reports/eval.csv")), std::string::npos)
      << "a lone model keeps the default CSV: " << t.output;
}

// A workspace of a synthetic map whose test poses are known: the baseline recovers one view within a centimetre and
// counts the other (clutter only) as a failure with infinite errors, which the statistics and the JSON carry.
TEST_F(CliEval, BaselineRecoversKnownPosesAndCountsFailures) {
  test::PnpScene scene(300);
  synth::Workspace w;
  w.scene.name = "synthetic";
  w.scene.kind = synth::SceneKind::indoor;
  w.scene.grid = 16;
  w.scene.intrinsics = test::camera();
  w.scene.source = "test";
  w.map = scene.map;
  const synth::Pose truth = test::pose(15, 3, {0.8, 0.2, -0.4});
  w.test.push_back(scene.test_view(truth, 2, 0.25, 40, 20));
  w.test.back().name = "seen.png";
  w.test.push_back(scene.test_view(test::pose(0, 0, {0, 0, 0}), 1000, 0, 150, 0));
  w.test.back().name = "clutter.png";
  synth::write_workspace(dir.file("ws"), w);
  train();
  const RunResult r = sppnet("eval " + ws() + " --baseline pnp --json");
  ASSERT_NO_FATAL_FAILURE(expect_ran_with_model(r));
  const nlohmann::json doc = document(r);
  ASSERT_TRUE(doc.is_object()) << r.output;
  const nlohmann::json& p = doc["baseline"];
  EXPECT_EQ(p["localized"], 1) << p.dump(2);
  EXPECT_EQ(p["failures"], 1);
  EXPECT_TRUE(p["median_m"].is_null()) << "the mean of a finite error and +inf";
  EXPECT_TRUE(p["mean_deg"].is_null());
  EXPECT_EQ(p["acc"]["0.25m_2deg"], 0.5);

  const Table csv = read_csv(dir.file("ws/reports/eval_pnp.csv"));
  ASSERT_EQ(csv.size(), 3u);
  ASSERT_EQ(csv[1].size(), 23u);
  EXPECT_EQ(csv[1][0], "seen.png");
  EXPECT_EQ(csv[1][17], "1");
  EXPECT_LT(std::stod(csv[1][15]), 0.01) << "position error of the recovered pose";
  EXPECT_LT(std::stod(csv[1][16]), 0.1) << "rotation error";
  const Eigen::Vector3d estimate(std::stod(csv[1][8]), std::stod(csv[1][9]), std::stod(csv[1][10]));
  EXPECT_NEAR((estimate - truth.c).norm(), std::stod(csv[1][15]), 1e-12);
  EXPECT_GE(std::stoi(csv[1][19]), 100);
  EXPECT_GE(std::stoi(csv[1][18]), std::stoi(csv[1][19]));
  EXPECT_EQ(csv[2][0], "clutter.png");
  EXPECT_EQ(csv[2][17], "0");
  EXPECT_EQ(csv[2][15], "inf");
  EXPECT_EQ(csv[2][8], "") << "no estimate";
  EXPECT_LT(std::stoi(csv[2][18]), 12);

  // A map without descriptors (imported without SIFT) cannot be matched: refused before any model's report.
  for (synth::View& v : w.map.views) {
    for (synth::Keypoint& k : v.keypoints) k.descriptor = {};
  }
  synth::write_workspace(dir.file("bare"), w);
  expect_bad_input(sppnet("eval " + q("bare") + " --model " + q("ws/models/model.sppc") + " --baseline pnp"),
                   dir.file("bare") + ": descriptor matching: no map point has an observation with a SIFT descriptor");
  EXPECT_FALSE(fs::exists(dir.file("bare/reports")));
}

// run_eval, as `sppnet demo` calls it: quiet, and the document `eval --json` prints (all but the timings).
TEST_F(CliEval, RunEvalGivesTheJsonDocumentQuietly) {
  import_seven_scenes();
  train();
  apps::EvalRequest request;
  request.workspace = dir.file("ws");
  request.baseline = apps::kBaselinePnp;
  request.csv = dir.file("api/eval.csv");
  request.notes = nullptr;
  request.print_table = false;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  nlohmann::json doc = apps::run_eval(request);
  const std::string out = ::testing::internal::GetCapturedStdout(), err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "") << "no notes and no validation message";
  EXPECT_EQ(doc["models"][0]["csv"], dir.file("api/eval.csv"));
  EXPECT_EQ(doc["baseline"]["csv"], dir.file("api/eval_pnp.csv"));
  EXPECT_EQ(doc["svg"], dir.file("api/eval_cdf.svg"));
  for (const char* file : {"api/eval.csv", "api/eval_pnp.csv", "api/eval_cdf.svg"}) {
    EXPECT_TRUE(fs::exists(dir.file(file))) << file;
  }

  const RunResult r = sppnet("eval " + ws() + " --baseline pnp --json --csv " + q("cli/eval.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json cli = document(r);
  ASSERT_TRUE(cli.is_object()) << r.output;
  for (nlohmann::json* d : {&doc, &cli}) {  // what differs by run: timings and the paths asked for
    d->erase("svg");
    for (nlohmann::json* row : {&(*d)["models"][0], &(*d)["baseline"]}) {
      for (const char* key : {"seconds", "views_per_s", "index_seconds", "csv"}) row->erase(key);
    }
  }
  EXPECT_EQ(doc, cli) << doc.dump(2) << "\n" << cli.dump(2);
}

// A share (fit's passes): the map is indexed once, each view set matched once, and every evaluation gives what it
// gives alone; a share of one workspace refuses another.
TEST_F(CliEval, AShareIndexesOnceAndChangesNoResult) {
  import_seven_scenes();
  train();
  auto evaluate = [&](const std::string& views, const std::string& name, std::shared_ptr<apps::EvalShare> share,
                      std::string* notes) {
    apps::EvalRequest r;
    r.workspace = dir.file("ws");
    r.views = views;
    r.keypoints = apps::kKeypointsMapMatched;
    r.csv = dir.file(name + "/eval.csv");
    r.print_table = false;
    r.share = std::move(share);
    char* text = nullptr;
    size_t size = 0;
    r.notes = ::open_memstream(&text, &size);
    nlohmann::json doc = apps::run_eval(r);
    std::fclose(r.notes);
    *notes = std::string(text, size);
    std::free(text);
    for (nlohmann::json& m : doc["models"]) {
      for (const char* key : {"seconds", "views_per_s", "csv"}) m.erase(key);
    }
    doc.erase("svg");
    return doc;
  };
  std::string notes;
  const nlohmann::json test_alone = evaluate("test", "alone", nullptr, &notes);
  const nlohmann::json train_alone = evaluate("train", "alone_train", nullptr, &notes);
  EXPECT_NE(notes.find("map descriptors of"), std::string::npos) << notes;

  const std::shared_ptr<apps::EvalShare> share = apps::make_eval_share();
  EXPECT_EQ(evaluate("test", "shared1", share, &notes), test_alone);
  EXPECT_NE(notes.find("map descriptors of"), std::string::npos) << "the first one indexes: " << notes;
  EXPECT_EQ(evaluate("train", "shared2", share, &notes), train_alone) << "its own views matched, not the test's";
  EXPECT_EQ(notes.find("map descriptors of"), std::string::npos) << "indexed once: " << notes;
  EXPECT_EQ(evaluate("test", "shared3", share, &notes), test_alone);
  EXPECT_NE(notes.find("keypoints: the models see the "), std::string::npos) << notes;

  fs::copy(dir.file("ws"), dir.file("other"), fs::copy_options::recursive);
  apps::EvalRequest other;
  other.workspace = dir.file("other");
  other.share = share;
  other.notes = nullptr;
  other.print_table = false;
  EXPECT_THROW(apps::run_eval(other), std::logic_error);
}

// --encodings K: said in the JSON; K = 1 is the default's prediction, K = 0 is refused.
TEST_F(CliEval, EncodingsAreCountedAndZeroIsRefused) {
  import_seven_scenes();
  train();
  const RunResult one = sppnet("eval " + ws() + " --json --csv " + q("one/eval.csv"));
  const RunResult k1 = sppnet("eval " + ws() + " --encodings 1 --json --csv " + q("k1/eval.csv"));
  const RunResult k4 = sppnet("eval " + ws() + " --encodings 4 --json --csv " + q("k4/eval.csv"));
  for (const RunResult* r : {&one, &k1, &k4}) ASSERT_EQ(r->status, 0) << r->output;
  const nlohmann::json a = document(one), b = document(k1), c = document(k4);
  EXPECT_EQ(a["models"][0]["encodings"], 1);
  EXPECT_EQ(c["models"][0]["encodings"], 4);
  EXPECT_EQ(a["models"][0]["median_m"], b["models"][0]["median_m"]);
  EXPECT_EQ(a["models"][0]["median_deg"], b["models"][0]["median_deg"]);
  const RunResult zero = sppnet("eval " + ws() + " --encodings 0 --csv " + q("zero/eval.csv"));
  EXPECT_EQ(zero.status, 2) << zero.output;
  EXPECT_NE(zero.output.find("--encodings"), std::string::npos) << zero.output;
  EXPECT_FALSE(fs::exists(dir.file("zero/eval.csv")));
}

TEST_F(CliEval, BadModelsAndBaselinesWriteNothing) {
  import_seven_scenes();
  train();
  fs::create_directories(dir.file("other"));
  fs::copy_file(dir.file("ws/models/model.sppc"), dir.file("other/model.sppc"));
  fs::copy_file(dir.file("ws/models/model.sppc"), dir.file("pnp.sppc"));
  const std::string model = " --model " + q("ws/models/model.sppc");
  expect_bad_input(sppnet("eval " + ws() + model + " --model " + q("missing.sppc")),
                   dir.file("missing.sppc") + ": expected a model file");
  expect_bad_input(sppnet("eval " + ws() + model + " --model " + q("other/model.sppc")),
                   dir.file("other/model.sppc") + ": a model is named by its file's stem, and \"model\" already names " +
                       dir.file("ws/models/model.sppc"));
  expect_bad_input(sppnet("eval " + ws() + " --model " + q("pnp.sppc") + " --baseline pnp"),
                   dir.file("pnp.sppc") + ": a model is named by its file's stem, and \"pnp\" already names the baseline");
  const RunResult r = sppnet("eval " + ws() + " --baseline foo");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--baseline"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("foo"), std::string::npos) << r.output;
  const RunResult negative = sppnet("eval " + ws() + " --seed -1");
  EXPECT_EQ(negative.status, 2) << negative.output;
  EXPECT_NE(negative.output.find("--seed: expected a non-negative whole number, found '-1'"), std::string::npos)
      << negative.output;
  // A report path that cannot be written is refused before any prediction: here the baseline's CSV is a folder.
  fs::create_directories(dir.file("ws/reports/eval_pnp.csv"));
  expect_bad_input(sppnet("eval " + ws() + " --baseline pnp"),
                   dir.file("ws/reports/eval_pnp.csv") + ": expected a file name to write");
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval.csv")));
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval_model.csv")));
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval_cdf.svg")));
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

// The synthetic training views of a workspace that has none: refused naming the file and what to run, before any
// model is read or any report written.
TEST_F(CliEval, SyntheticTrainingViewsNeedSynthFirst) {
  import_seven_scenes();
  train();
  RunResult r = sppnet("eval " + ws() + " --views synthetic");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("ws/synth.views")), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run `sppnet synth WS` first"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/reports/eval_synthetic.csv")));
  r = sppnet("eval " + ws() + " --views synthetic --max-views 0");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--max-views"), std::string::npos) << r.output;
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
  for (const char* flag : {"--model", "--baseline", "--views", "--batch", "--json", "--csv"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace sppnet::test
