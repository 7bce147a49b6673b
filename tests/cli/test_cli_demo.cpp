// `sppnet demo --tiny --training-seeds 2 --synthetic-steps 150` through the CLI: every stage runs on the rendered
// courtyard, each model trains for its own steps, the report has the shape the README promises (the first pair's
// table and the mean over both pairs), and training reduced the error against an untrained model. Also
// `sppnet synth` and `info` on the demo's workspace.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/cli/run_sppnet.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(CliDemo, TinyDemoRunsEveryStageAndWritesTheReport) {
  TempDir dir;
  const std::string out = dir.file("demo");
  const RunResult r = sppnet("demo --tiny --training-seeds 2 --synthetic-steps 150 -o " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* stage : {"[1/6]", "[2/6]", "[3/6]", "[4/6]", "[5/6]", "[6/6]"})
    EXPECT_NE(r.output.find(stage), std::string::npos) << stage << "\n" << r.output;
  EXPECT_NE(r.output.find("real+synthetic against real-only"), std::string::npos) << r.output;

  const nlohmann::json doc = read_json(out + "/reports/demo.json");
  // Each model trains for its own step budget, on the same schedule: the setting's 200 steps for the real-only
  // model, the 150 asked for the real+synthetic one.
  EXPECT_NE(r.output.find("200 steps of the real-only model and 150 of the real+synthetic one"), std::string::npos)
      << r.output;
  EXPECT_EQ(doc["demo"]["steps"], 200);
  EXPECT_EQ(doc["demo"]["synthetic_steps"], 150);
  EXPECT_EQ(doc["demo"]["synthetic_warmup_steps"], 15);
  EXPECT_EQ(doc["demo"]["synthetic_lr_step_steps"], 100);
  EXPECT_EQ(doc["demo"]["warmup_steps"], 20);  // the real-only model keeps its own schedule
  EXPECT_EQ(doc["demo"]["lr_step_steps"], 133);
  // The comparison is against the strongest real-only setting found: standardised descriptors.
  EXPECT_EQ(doc["demo"]["real_only_section"]["standardise-descriptors"], true) << doc["demo"].dump();
  EXPECT_NE(r.output.find("trained 150 steps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trained 200 steps"), std::string::npos) << r.output;
  ASSERT_EQ(doc["models"].size(), 2u);
  EXPECT_EQ(doc["models"][0]["name"], "real-only");
  EXPECT_EQ(doc["models"][1]["name"], "real+synthetic");
  for (const auto& m : doc["models"]) {
    EXPECT_TRUE(m["median_m"].is_number()) << m.dump();
    EXPECT_TRUE(m["median_deg"].is_number()) << m.dump();
    EXPECT_TRUE(m["acc"].is_object()) << m.dump();
  }
  EXPECT_EQ(doc["baseline"]["name"], "pnp");
  // The table's poses are averaged over the setting's keypoint choices; the paper's single choice is reported beside.
  EXPECT_EQ(doc["demo"]["encodings"], 2);
  for (const auto& m : doc["models"]) EXPECT_EQ(m["encodings"], 2) << m.dump();
  const nlohmann::json& single = doc["demo"]["single_encoding"];
  for (const char* name : {"real", "synthetic"}) {
    EXPECT_TRUE(single[name]["median_m"].is_number()) << single.dump();
    EXPECT_TRUE(single[name]["median_deg"].is_number()) << single.dump();
  }
  EXPECT_TRUE(fs::exists(out + "/reports/eval_single_real+synthetic.csv"));
  EXPECT_NE(r.output.find("with the paper's single choice"), std::string::npos) << r.output;
  EXPECT_GT(doc["demo"]["synthetic_views"].get<int>(), 0);
  // How far the synthetic views lie from the nearest training camera (the position error of guessing that camera):
  // outdoors a view is shifted at most 2.5 m along each of two ground-plane axes from its source pose.
  const double nearest = doc["demo"]["synthetic_nearest_camera_m"];
  EXPECT_GT(nearest, 0.0);
  EXPECT_LT(nearest, 2.5 * std::sqrt(2.0));
  EXPECT_NE(r.output.find("from the nearest training camera"), std::string::npos) << r.output;
  // Where the error comes from: both models on their real training images, on a sample of the synthetic training
  // views, on synthetic views at the test poses, on the real test images (the table's medians again) and on them
  // with only their keypoints that match a map point. The
  // real-only model fits the 24 images it was trained on better than it places the test path's.
  const nlohmann::json& diagnosis = doc["demo"]["diagnosis"];
  for (const char* set : {"train", "synthetic_train", "synthetic_test", "test", "test_map_matched"}) {
    for (const char* name : {"real", "synthetic"}) {
      EXPECT_TRUE(diagnosis[set][name]["median_m"].is_number()) << set << " " << name << " " << diagnosis.dump();
      EXPECT_TRUE(diagnosis[set][name]["median_deg"].is_number()) << set << " " << name << " " << diagnosis.dump();
    }
  }
  EXPECT_EQ(diagnosis["test"]["synthetic"]["median_m"], doc["models"][1]["median_m"]);
  EXPECT_LT(diagnosis["train"]["real"]["median_m"].get<double>(), diagnosis["test"]["real"]["median_m"].get<double>());
  EXPECT_NE(r.output.find("where the error comes from"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("real training images (the fit)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("synthetic training views (the fit on them)"), std::string::npos) << r.output;
  // The test images again with only their map-matched keypoints: fewer keypoints, other poses.
  EXPECT_NE(r.output.find("real test images, map-matched keypoints only"), std::string::npos) << r.output;
  EXPECT_NE(diagnosis["test_map_matched"]["synthetic"]["median_m"], diagnosis["test"]["synthetic"]["median_m"]);
  EXPECT_TRUE(fs::exists(out + "/reports/eval_map-matched_real+synthetic.csv"));
  EXPECT_TRUE(fs::exists(out + "/reports/eval_synthetic_real+synthetic.csv"));
  // How much the synthetic views at the test poses look like the real images there, made with the training's
  // synthesis options (scene.json records them).
  const nlohmann::json& realism = doc["demo"]["realism"];
  EXPECT_GT(realism["views"].get<int>(), 0) << realism.dump();
  EXPECT_EQ(realism["options"], "the options synth.views was made with") << realism.dump();
  for (const char* key : {"projected_near_2px", "projected_near_4px", "synthetic_near_4px", "real_near_4px", "cell_jaccard"}) {
    EXPECT_GE(realism["median"][key].get<double>(), 0.0) << key;
    EXPECT_LE(realism["median"][key].get<double>(), 1.0) << key;
  }
  EXPECT_EQ(realism["median"]["kinds"]["fill"]["per_view"].get<double>(), 0.0) << "the recipes fill nothing: " << realism.dump();
  EXPECT_GT(realism["median"]["projected_near_4px"].get<double>(), 0.2) << "projected map points land on real keypoints";
  EXPECT_NE(r.output.find("realism of the synthetic views at the"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + "/reports/eval_synthetic-test_realism.csv"));
  EXPECT_GT(doc["demo"]["map_points"].get<int>(), 100);
  // No fill of uncovered cells (it lands where real images have nothing, and the models chosen on the validation
  // routes did as well or better without it): demo.json records the synthesis settings, synth says none were filled.
  EXPECT_EQ(doc["demo"]["fill_uncovered_grid"], 0);
  EXPECT_EQ(doc["demo"]["synth_section"]["per-pose"], doc["demo"]["per_pose"]) << doc["demo"].dump();
  double uncovered = -1;
  const size_t kp = r.output.find("keypoints per view: ");
  ASSERT_NE(kp, std::string::npos) << r.output;
  const size_t at_uncovered = r.output.find("uncovered ", kp);
  ASSERT_NE(at_uncovered, std::string::npos) << r.output;
  ASSERT_EQ(std::sscanf(r.output.c_str() + at_uncovered, "uncovered %lf", &uncovered), 1);
  EXPECT_EQ(uncovered, 0);
  EXPECT_TRUE(fs::exists(doc["svg"].get<std::string>()));
  // Two pairs of models, training seeds 1 and 2: the first is the table's, and the mean is over both.
  const nlohmann::json& seeds = doc["demo"]["training_seeds"];
  ASSERT_EQ(seeds["per_seed"].size(), 2u) << seeds.dump();
  for (int k = 0; k < 2; ++k) EXPECT_EQ(seeds["per_seed"][k]["training_seed"], k + 1) << seeds.dump();
  for (const char* key : {"median_m", "median_deg"}) {
    EXPECT_EQ(seeds["per_seed"][0]["real"][key], doc["models"][0][key]) << seeds.dump();
    EXPECT_EQ(seeds["per_seed"][0]["synthetic"][key], doc["models"][1][key]) << seeds.dump();
    for (const char* name : {"real", "synthetic"}) {
      const double first = seeds["per_seed"][0][name][key], second = seeds["per_seed"][1][name][key];
      const double mean = (first + second) / 2;
      EXPECT_NEAR(seeds["mean"][name][key].get<double>(), mean, 1e-9) << seeds.dump();
    }
  }
  EXPECT_NE(seeds["per_seed"][1]["real"]["median_m"], seeds["per_seed"][0]["real"]["median_m"])
      << "the second pair is trained from another seed";
  EXPECT_TRUE(seeds["median_position_reduction"].is_number()) << seeds.dump();
  for (const char* m : {"real-only-seed-2.sppc", "real+synthetic-seed-2.sppc"})
    EXPECT_TRUE(fs::exists(out + "/workspace/models/" + m)) << m;
  EXPECT_NE(r.output.find("over 2 pairs of models (training seeds 1 to 2"), std::string::npos) << r.output;
  const RunResult none = sppnet("demo --tiny --training-seeds 0 -o " + dir.file("none"));
  EXPECT_NE(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("--training-seeds"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(dir.file("none")));

  // `info` reports the synthetic views the demo made.
  const std::string ws = out + "/workspace";
  const RunResult info = sppnet("info " + ws);
  EXPECT_TRUE(has_line(info.output, "synthetic views: " + std::to_string(doc["demo"]["synthetic_views"].get<int>())))
      << info.output;

  // Training reduced the error: on the views it was trained on, the demo's real-only model does better than an
  // untrained one (one step at a vanishing learning rate). (The tiny demo's few steps say nothing about the test
  // path; the full demo measures that.)
  const std::string untrained = ws + "/models/untrained.sppc";
  ASSERT_EQ(sppnet("train " + ws + " --grid 16 --width 0.0625 --batch 8 --steps 1 --lr 1e-12 -o " + untrained).status, 0);
  const RunResult e = sppnet("eval " + ws + " --views train --model " + untrained + " --model " + ws +
                             "/models/real-only.sppc --json --csv " + dir.file("train_eval.csv"));
  ASSERT_EQ(e.status, 0) << e.output;
  const nlohmann::json u = nlohmann::json::parse(e.output.substr(e.output.find('{')));
  ASSERT_EQ(u["models"][1]["name"], "real-only");
  const double trained_m = u["models"][1]["median_m"], untrained_m = u["models"][0]["median_m"];
  const double trained_deg = u["models"][1]["median_deg"], untrained_deg = u["models"][0]["median_deg"];
  EXPECT_LT(trained_m + trained_deg / 10, untrained_m + untrained_deg / 10)
      << "trained " << trained_m << " m " << trained_deg << " deg, untrained " << untrained_m << " m "
      << untrained_deg << " deg";

  // The test poses as synthetic views: one per test frame the pruning keeps, named after it, evaluated like the
  // real test images (--views synthetic-test; its CSV is eval_synthetic-test.csv by default).
  const RunResult st = sppnet("eval " + ws + " --views synthetic-test --model " + ws + "/models/real+synthetic.sppc --json");
  ASSERT_EQ(st.status, 0) << st.output;
  const nlohmann::json sd = nlohmann::json::parse(st.output.substr(st.output.find('{')));
  EXPECT_EQ(sd["view_set"], "synthetic-test");
  EXPECT_GT(sd["views"].get<int>(), 0);
  EXPECT_LE(sd["views"].get<int>(), doc["demo"]["test_frames"].get<int>());
  EXPECT_TRUE(sd["models"][0]["median_m"].is_number()) << sd.dump();
  std::ifstream csv(ws + "/reports/eval_synthetic-test.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), sd["views"].get<size_t>() + 1) << "header + one row per view";
  EXPECT_EQ(lines[1].rfind("images/test/", 0), 0u) << lines[1];

  // The workspace's own synthetic training views, rebuilt as the trainer draws them: an evenly spaced sample of
  // --max-views, said with how many synth.views holds; the real-only model was never fitted to them.
  const RunResult own = sppnet("eval " + ws + " --views synthetic --max-views 3 --model " + ws +
                               "/models/real+synthetic.sppc --model " + ws + "/models/real-only.sppc --json");
  ASSERT_EQ(own.status, 0) << own.output;
  const nlohmann::json od = nlohmann::json::parse(own.output.substr(own.output.find('{')));
  EXPECT_EQ(od["view_set"], "synthetic");
  EXPECT_EQ(od["views"], 3);
  EXPECT_EQ(od["views_available"], doc["demo"]["synthetic_views"]);
  EXPECT_NE(own.output.find("synthetic training views: 3 of the " + std::to_string(od["views_available"].get<int>()) +
                            " in synth.views"), std::string::npos) << own.output;
  std::ifstream own_csv(ws + "/reports/eval_synthetic_real+synthetic.csv");
  std::vector<std::string> own_lines;
  for (std::string line; std::getline(own_csv, line);) own_lines.push_back(line);
  ASSERT_EQ(own_lines.size(), 4u) << "header + one row per sampled view";
  EXPECT_EQ(own_lines[1].rfind("synthetic/", 0), 0u) << own_lines[1];

  // A synthetic view over the real image at its pose: the overlay is written and that view's realism printed.
  const std::string frame = out + "/scene/images/test/frame-00000.png";
  const RunResult overlay = sppnet("viz " + ws + " " + frame + " --synthetic -o " + dir.file("overlay.png"));
  ASSERT_EQ(overlay.status, 0) << overlay.output;
  EXPECT_NE(overlay.output.find("realism of the synthetic views at the 1 test poses"), std::string::npos)
      << overlay.output;
  EXPECT_TRUE(fs::exists(dir.file("overlay.png")));
  const RunResult stranger = sppnet("viz " + ws + " " + dir.file("overlay.png") + " --synthetic -o " + dir.file("o2.png"));
  EXPECT_EQ(stranger.status, 2) << stranger.output;
  EXPECT_NE(stranger.output.find("expected one of " + ws + "'s views"), std::string::npos) << stranger.output;

  // Only the keypoints that match a map point: fewer than all (the test images see what the map lacks), not none;
  // the index is built once for the models' filter and the baseline.
  const RunResult mm = sppnet("eval " + ws + " --keypoints map-matched --baseline pnp --model " + ws +
                              "/models/real+synthetic.sppc --csv " + ws + "/reports/mm.csv");
  ASSERT_EQ(mm.status, 0) << mm.output;
  size_t kept = 0, all = 0;
  const size_t at = mm.output.find("keypoints: the models see the ");
  ASSERT_NE(at, std::string::npos) << mm.output;
  ASSERT_EQ(std::sscanf(mm.output.c_str() + at, "keypoints: the models see the %zu of %zu", &kept, &all), 2);
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, all);
  const RunResult mj = sppnet("eval " + ws + " --keypoints map-matched --model " + ws + "/models/real+synthetic.sppc --json");
  ASSERT_EQ(mj.status, 0) << mj.output;
  const nlohmann::json md = nlohmann::json::parse(mj.output.substr(mj.output.find('{')));
  EXPECT_EQ(md["keypoints"], "map-matched");
  EXPECT_TRUE(md["models"][0]["median_m"].is_number()) << md.dump();
  EXPECT_EQ(nlohmann::json::parse(st.output.substr(st.output.find('{')))["keypoints"], "all");
  const RunResult bad = sppnet("eval " + ws + " --keypoints some");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("error: --keypoints"), std::string::npos) << bad.output;

  // One input per model: each model sees what it would alone, and the document says which.
  const std::string rs = ws + "/models/real+synthetic.sppc", ro = ws + "/models/real-only.sppc";
  const RunResult mixed = sppnet("eval " + ws + " --keypoints map-matched,all --model " + rs + " --model " + ro +
                                 " --csv " + ws + "/reports/mixed.csv --json");
  ASSERT_EQ(mixed.status, 0) << mixed.output;
  const nlohmann::json xd = nlohmann::json::parse(mixed.output.substr(mixed.output.find('{')));
  EXPECT_EQ(xd["models"][0]["keypoints"], "map-matched");
  EXPECT_EQ(xd["models"][1]["keypoints"], "all");
  EXPECT_EQ(xd["models"][0]["median_m"], md["models"][0]["median_m"]);
  const RunResult alone = sppnet("eval " + ws + " --model " + ro + " --csv " + ws + "/reports/alone.csv --json");
  ASSERT_EQ(alone.status, 0) << alone.output;
  const nlohmann::json ad = nlohmann::json::parse(alone.output.substr(alone.output.find('{')));
  EXPECT_EQ(xd["models"][1]["median_m"], ad["models"][0]["median_m"]);
  EXPECT_NE(mixed.output.find("keypoints: real+synthetic (the others all keypoints) see the "), std::string::npos)
      << mixed.output;
  const RunResult miscounted = sppnet("eval " + ws + " --keypoints map-matched,all,all --model " + rs);
  EXPECT_EQ(miscounted.status, 2) << miscounted.output;
  EXPECT_NE(miscounted.output.find("3 inputs for 1 models"), std::string::npos) << miscounted.output;
  const RunResult badlist = sppnet("eval " + ws + " --keypoints all,some --model " + rs);
  EXPECT_EQ(badlist.status, 2) << badlist.output;
  EXPECT_NE(badlist.output.find("error: --keypoints"), std::string::npos) << badlist.output;
}

TEST(CliDemo, ABadDemoFolderIsRefusedBeforeAnyWork) {
  TempDir dir;
  std::ofstream(dir.file("keep.txt")) << "mine";
  const RunResult r = sppnet("demo --tiny -o " + dir.path());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("expected a new folder or an earlier demo's"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("keep.txt")));
}

}  // namespace
}  // namespace sppnet::test
